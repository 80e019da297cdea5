# Ball-in-a-cup: the mentor's initial adaptive Petri net definition.
#
# Heights are the ball's over the string's anchor at the cup's bottom (ball_z, m): it hangs at
# -0.3; the rim is at +0.116, and the ball rests in the cup at about +0.04. "In the cup" is the
# ball's centre inside the cup's walls below the rim as the camera sees it (|ball_x| < 0.03,
# 0 < ball_z < 0.1); success is the ball held there for 0.7 s (t4, or t2, into P3; then t7 if
# it is still in): the judge asks for half a second in dm_control's target, which the ball
# reaches once it has settled. The net has no way back from a miss: t5 and t8 end the trial,
# and the learner may add a recovery transition back to swinging.
# Stop motions (t5, t6, t8) have priority 1 so that they win any conflict; among the rest the
# first declared wins (compskill.petri.apn), so the catches t1 and t2 come before the swing t3,
# whose condition holds all the time the ball is below the top of its circle.
format: compskill-skill
format_version: 1
name: ball_in_cup
description: Swing the ball up on its string and catch it in the cup
state: [cup_x, cup_z, cup_vx, cup_vz, ball_x, ball_z, ball_vx, ball_vz, ball_apex, ball_std,
  cam_age]
control: [x, z]
places:
  P0: {tokens: 1, description: "the ball hanging"}
  P1: {description: swinging}
  P2: {description: "the ball in flight"}
  P3: {description: "the ball in the cup, held"}
  PF_success: {role: success, description: "the ball held in the cup"}
  PF_fail: {role: failure, description: "missed, dropped, or ran out of time"}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: none
    condition: {kind: always}
    description: start (immediate)
  t1:
    inputs: [P1]
    outputs: [P2]
    policy: catch
    form: reactive
    condition: {kind: above, var: ball_z, value: 0.1}
    duration: 1.2
    termination:
      kind: any
      of:
        - {kind: below, var: ball_z, value: -0.15}
        - &in_cup
          kind: all
          of:
            - {kind: between, var: ball_x, low: -0.03, high: 0.03}
            - {kind: between, var: ball_z, low: 0.0, high: 0.1}
    description: the ball flies above the cup; move the cup under it until it is in
  t2:
    inputs: [P1]
    outputs: [P3]
    policy: catch
    form: reactive
    condition: *in_cup
    duration: 0.7
    termination: {kind: not, of: *in_cup}
    description: the ball fell into the cup while swinging; hold it
  t3:
    inputs: [P1]
    outputs: [P1]
    policy: swing
    form: reactive
    condition: {kind: below, var: ball_z, value: 0.3}
    duration: 0.5
    termination: {kind: above, var: ball_z, value: 0.05}
    description: swing (or toss) the ball up; ends once the ball is above the anchor, where t1 may fire
  t4:
    inputs: [P2]
    outputs: [P3]
    policy: catch
    form: reactive
    condition: *in_cup
    duration: 0.7
    termination: {kind: not, of: *in_cup}
    description: the ball is in the cup; hold it there
  t5:
    inputs: [P2]
    outputs: [PF_fail]
    policy: none
    condition: {kind: not, of: *in_cup}
    priority: 1
    description: missed, the catch ended without the ball in the cup
  t6:
    inputs: [P1]
    outputs: [PF_fail]
    policy: none
    condition: {kind: skill_elapsed, seconds: 9.0}
    priority: 1
    description: timeout, the swing took too long
  t7:
    inputs: [P3]
    outputs: [PF_success]
    policy: none
    condition: *in_cup
    description: success, the ball stayed in the cup
  t8:
    inputs: [P3]
    outputs: [PF_fail]
    policy: none
    condition: {kind: not, of: *in_cup}
    priority: 1
    description: dropped, the ball left the cup while held
audit: []
