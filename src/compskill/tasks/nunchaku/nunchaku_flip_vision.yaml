# The nunchaku flipping trick with the robot's eyes: the net of Fig. 5 on the senses of
# compskill/NunchakuFlip-v1 (issue 16).
#
# Source: "Robot Composite Learning and the Nunchaku Flipping Challenge", Section IV and Fig. 5,
# as nunchaku_flip.yaml (read its header), with a camera beside the paper's senses: the state
# adds what the camera and the predictive filter (Section III-C, Eq. (11)-(13)) give each
# millisecond, stick 1's and stick 2's pose and rates relative to the fist and their
# uncertainty (compskill.tasks.nunchaku.vision). P2 (chain rolling) becomes a feedback phase:
# - t2 (hand release and throw) ends once the camera sees stick 1 flipped by 240 deg
#   (stick1_angle, 0 while held, falls to -4.19 rad), where the mentor starts to track it;
# - t3 (back-palm contact control) fires while the chain is on the back of the fist and the
#   flip is short of that;
# - t4 (regrasp) is a feedback catch: a reactive policy from the stick's estimate and the arm
#   to the joint commands, firing on a condition on the estimate (learned by Eq. (4));
# - t7 stops when the stick is lost (its estimate's uncertainty above 0.2 m), out of reach
#   (its centre more than 0.5 m from the fist) or the catch takes too long.
format: compskill-skill
format_version: 1
name: nunchaku_flip_vision
description: Nunchaku flipping trick seen by a camera (paper Section IV, Fig. 5; issue 16)
state: [q1, q2, q3, q4, q5, q6, dq1, dq2, dq3, dq4, dq5, dq6, tau1, tau2, tau3, tau4, tau5, tau6,
  hand_closure, touch_fingers, touch_palm, touch_back, wrist_fx, wrist_fy, wrist_fz, wrist_tx,
  wrist_ty, wrist_tz, wrist_force,
  stick1_x, stick1_z, stick1_angle, stick1_vx, stick1_vz, stick1_rate, stick1_std, stick2_x,
  stick2_z, stick2_angle, stick2_vx, stick2_vz, stick2_rate, stick2_std, cam_age, cam_ready]
control: [dq1_cmd, dq2_cmd, dq3_cmd, dq4_cmd, dq5_cmd, dq6_cmd, hand_cmd]
places:
  P0: {tokens: 1, description: "initial state: the hand holds one stick, no motion"}
  P1: {description: swing-up}
  P2: {description: chain rolling}
  P3: {description: regrasp}
  PF_success: {role: success, description: final success}
  PF_fail: {role: failure, description: final failure}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: start_motion
    form: reactive
    fire_prob: 1.0
    condition: {kind: always}
    duration: 0.2
    description: start of motion
  t1:
    inputs: [P1]
    outputs: [P1]
    policy: swing
    form: reactive
    fire_prob: 1.0
    condition: {kind: below, var: wrist_force, value: 20.0}
    duration: 0.5
    termination: {kind: above, var: wrist_force, value: 20.0}
    description: swing; fires while the sensor reading is below the threshold and increases the
      swing amplitude
  t2:
    inputs: [P1]
    outputs: [P2]
    policy: release
    form: contextual
    fire_prob: 0.9
    condition: {kind: above, var: wrist_force, value: 20.0}
    duration: 1.5
    termination: {kind: below, var: stick1_angle, value: -4.19}
    description: hand release and throw; has a probability to fire once the sensor reading
      exceeds the threshold; ends once the camera sees stick 1 flipped by 240 deg
  t6:
    inputs: [P1]
    outputs: [PF_fail]
    policy: stop_motion
    form: reactive
    fire_prob: 1.0
    condition: {kind: skill_elapsed, seconds: 8.0}
    duration: 0.5
    priority: 1
    description: stop motion when the running time exceeds the threshold
  t3:
    inputs: [P2]
    outputs: [P2]
    policy: back_palm_contact
    form: contextual
    fire_prob: 1.0
    condition:
      kind: all
      of:
      - {kind: above, var: touch_back, value: 1.0}
      - {kind: above, var: stick1_angle, value: -4.19}
    duration: 0.1
    termination: {kind: below, var: touch_back, value: 1.0}
    description: back-palm contact control while the chain rolls over the back of the hand
  t4:
    inputs: [P2]
    outputs: [P3]
    policy: regrasp
    form: reactive
    fire_prob: 1.0
    condition: {kind: below, var: stick1_angle, value: -4.19}
    duration: 0.6
    termination: {kind: above, var: touch_fingers, value: 5.0}
    description: regrasp by feedback; the fist meets the stick that the camera sees
  t7:
    inputs: [P2]
    outputs: [PF_fail]
    policy: stop_motion
    form: reactive
    fire_prob: 1.0
    condition:
      kind: any
      of:
      - {kind: place_elapsed, seconds: 1.0}
      - {kind: above, var: stick1_std, value: 0.2}
      - {kind: above, var: stick1_x, value: 0.5}
      - {kind: below, var: stick1_x, value: -0.5}
      - {kind: above, var: stick1_z, value: 0.5}
      - {kind: below, var: stick1_z, value: -0.5}
    duration: 0.5
    priority: 1
    description: stop motion when the stick is lost (its estimate's uncertainty above 0.2 m),
      out of reach (its centre 0.5 m from the fist) or the catch takes too long
  t5:
    inputs: [P3]
    outputs: [PF_success]
    policy: stop_motion
    form: reactive
    fire_prob: 1.0
    condition: {kind: above, var: touch_fingers, value: 5.0}
    duration: 0.5
    priority: 1
    description: stop motion on a successful regrasp (the fingers hold the stick)
  t8:
    inputs: [P3]
    outputs: [PF_fail]
    policy: stop_motion
    form: reactive
    fire_prob: 1.0
    condition:
      kind: all
      of:
      - {kind: place_elapsed, seconds: 0.5}
      - {kind: not, of: {kind: above, var: touch_fingers, value: 5.0}}
    duration: 0.5
    priority: 1
    description: stop motion on a failed regrasp (no stick in the fingers in time)
audit: []
