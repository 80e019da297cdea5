# The nunchaku flipping trick: the mentor's initial adaptive Petri net definition.
#
# Source: "Robot Composite Learning and the Nunchaku Flipping Challenge", Section IV and Fig. 5.
# P0 is the initial state: the hand holds one stick and is not moving. t0 starts the motion
# (swing-up, P1). In P1, t1 (swing) fires while the sensor reading is below a threshold and
# increases the swing amplitude; once the reading exceeds the threshold, the hand release t2 has
# a probability to fire (chain rolling, P2); if the running time goes beyond a threshold, the stop
# motion t6 fires. In P2, the back-palm contact control t3, the stop motion t7 and the regrasp t4
# fire on their probabilities and conditions. If the regrasp succeeds by the condition in P3, the
# stop motion t5 leads to the final success, otherwise the stop motion t8 to the final failure.
#
# The "sensor reading" of P1 is the wrist load cell's force magnitude (wrist_force, N): the
# centrifugal load of the swinging stick. All thresholds are initial guesses, to be tuned with
# the nunchaku environment; the learner changes probabilities and conditions (Eq. (3), (4)).
# Stop-motion transitions have priority 1 so that they win any conflict (compskill.petri.apn).
# Place time (place_elapsed) is not reset by the self-loops t1 and t3.
format: compskill-skill
format_version: 1
name: nunchaku_flip
description: Nunchaku flipping trick (paper Section IV, Fig. 5)
state: [q1, q2, q3, q4, q5, q6, dq1, dq2, dq3, dq4, dq5, dq6, tau1, tau2, tau3, tau4, tau5, tau6,
  hand_closure, touch_fingers, touch_palm, touch_back, wrist_fx, wrist_fy, wrist_fz, wrist_tx,
  wrist_ty, wrist_tz, wrist_force]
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
    duration: 0.15
    description: hand release; has a probability to fire once the sensor reading exceeds the
      threshold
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
    condition: {kind: above, var: touch_back, value: 1.0}
    duration: 0.1
    termination: {kind: below, var: touch_back, value: 1.0}
    description: back-palm contact control while the chain rolls over the back of the hand
  t4:
    inputs: [P2]
    outputs: [P3]
    policy: regrasp
    form: contextual
    fire_prob: 1.0
    condition:
      kind: all
      of:
      - {kind: place_elapsed, seconds: 0.3}
      - {kind: below, var: touch_back, value: 1.0}
    duration: 0.25
    termination: {kind: above, var: touch_fingers, value: 5.0}
    description: regrasp once the chain has rolled off the back of the hand
  t7:
    inputs: [P2]
    outputs: [PF_fail]
    policy: stop_motion
    form: reactive
    fire_prob: 1.0
    condition: {kind: place_elapsed, seconds: 2.0}
    duration: 0.5
    priority: 1
    description: stop motion when chain rolling takes too long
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
