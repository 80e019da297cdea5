# Cart-pole swing-up and balance: the mentor's initial adaptive Petri net definition.
#
# The inverted-pendulum test of the composite learning scheme (paper Section II-A, ref. [2]):
# the learner later adds a recovery transition from the fall state back to swinging
# (P2 -> P1), which this initial definition deliberately lacks: t4 ends the trial instead.
# Angles: the pole angle is 0 upright, so pole_cos = 1 upright and -1 hanging.
# Stop-motion transitions (t4, t5) have priority 1 so that they win any conflict.
format: compskill-skill
format_version: 1
name: pendulum_swingup
description: Cart-pole swing-up and balance
state: [cart_pos, cart_vel, pole_cos, pole_sin, pole_vel, effort]
control: [force]
places:
  P0: {tokens: 1, description: "at rest, pole hanging"}
  P1: {description: swinging up}
  P2: {description: balancing upright}
  PF_success: {role: success, description: balanced}
  PF_fail: {role: failure, description: "fell, or ran out of time"}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: start
    form: reactive
    fire_prob: 1.0
    condition: {kind: always}
    description: start (immediate)
  t1:
    inputs: [P1]
    outputs: [P1]
    policy: swing
    form: reactive
    fire_prob: 1.0
    condition: {kind: below, var: pole_cos, value: 0.85}
    duration: 0.5
    termination: {kind: above, var: pole_cos, value: 0.85}
    description: pump energy into the pole until it is near upright
  t2:
    inputs: [P1]
    outputs: [P2]
    policy: balance
    form: reactive
    fire_prob: 1.0
    condition: {kind: above, var: pole_cos, value: 0.85}
    duration: 3.0
    termination: {kind: below, var: pole_cos, value: 0.5}
    description: catch and balance for the hold time, or until the pole falls
  t3:
    inputs: [P2]
    outputs: [PF_success]
    policy: balance
    form: reactive
    fire_prob: 1.0
    condition: {kind: above, var: pole_cos, value: 0.9}
    description: success, the pole stayed up for the hold time
  t4:
    inputs: [P2]
    outputs: [PF_fail]
    policy: stop
    form: reactive
    fire_prob: 1.0
    condition: {kind: below, var: pole_cos, value: 0.5}
    priority: 1
    description: the pole fell (the learner may add a recovery transition back to P1)
  t5:
    inputs: [P1]
    outputs: [PF_fail]
    policy: stop
    form: reactive
    fire_prob: 1.0
    condition: {kind: skill_elapsed, seconds: 15.0}
    priority: 1
    description: timeout, the swing-up took too long
audit: []
