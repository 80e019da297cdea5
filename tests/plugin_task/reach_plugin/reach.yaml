format: compskill-skill
format_version: 1
name: reach
state: [pos, vel]
control: [push]
places:
  P0: {tokens: 1}
  P1: {}
  P2: {}
  PF_ok: {role: success}
  PF_fail: {role: failure}
transitions:
  t0: {inputs: [P0], outputs: [P1], policy: none}
  t1:
    inputs: [P1]
    outputs: [P2]
    policy: drive
    duration: 1.0
  t2:
    inputs: [P2]
    outputs: [PF_ok]
    policy: none
    condition: {kind: above, var: pos, value: 0.8}
  t3:
    inputs: [P2]
    outputs: [PF_fail]
    policy: none
    condition: {kind: below, var: pos, value: 0.8}
    priority: 1
