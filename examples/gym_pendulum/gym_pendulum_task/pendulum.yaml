# Swing up and balance Gymnasium's pendulum: a new user's adaptive Petri net definition.
# The angle is 0 upright: cos = 1 upright, -1 hanging. Stop transitions have priority 1.
format: compskill-skill
format_version: 1
name: gym_pendulum
description: Swing Gymnasium's pendulum up and balance it
state: [cos, sin, vel]
control: [torque]
places:
  P0: {tokens: 1, description: hanging}
  P1: {description: swinging up}
  P2: {description: balancing}
  PF_success: {role: success, description: balanced}
  PF_fail: {role: failure, description: "fell, or ran out of time"}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: none
    condition: {kind: always}
    description: start (immediate)
  t1:
    inputs: [P1]
    outputs: [P1]
    policy: swing
    form: reactive
    condition: {kind: below, var: cos, value: 0.85}
    duration: 0.5
    termination: {kind: above, var: cos, value: 0.85}
    description: pump energy until the pendulum is near upright
  t2:
    inputs: [P1]
    outputs: [P2]
    policy: balance
    form: reactive
    condition: {kind: above, var: cos, value: 0.85}
    duration: 3.0
    termination: {kind: below, var: cos, value: 0.5}
    description: catch and balance for 3 s, or until it falls
  t3:
    inputs: [P2]
    outputs: [PF_success]
    policy: none
    condition: {kind: above, var: cos, value: 0.9}
    description: success, it stayed up
  t4:
    inputs: [P2]
    outputs: [PF_fail]
    policy: none
    condition: {kind: below, var: cos, value: 0.5}
    priority: 1
    description: it fell
  t5:
    inputs: [P1]
    outputs: [PF_fail]
    policy: none
    condition: {kind: skill_elapsed, seconds: 9.0}
    priority: 1
    description: timeout, the swing-up took too long
