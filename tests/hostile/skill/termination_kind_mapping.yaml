format: compskill-skill
format_version: 1
name: hostile_base
description: the corpus's valid skill, broken one way per case
state: [x, v]
control: [u]
places:
  P0: {tokens: 1, description: start}
  P1: {description: moving}
  PF_ok: {role: success}
  PF_fail: {role: failure}
transitions:
  t0:
    inputs: [P0]
    outputs: [P1]
    policy: start
    condition: {kind: always}
  t1:
    inputs: [P1]
    outputs: [PF_ok]
    policy: reach
    form: reactive
    fire_prob: 0.5
    condition: {kind: above, var: x, value: 0.9}
    duration: 0.5
    termination: {kind: {a: 1}, var: v, value: 0.1}
    priority: 0
  t2:
    inputs: [P1]
    outputs: [PF_fail]
    policy: stop
    condition: {kind: skill_elapsed, seconds: 10.0}
    priority: 1
audit: []
