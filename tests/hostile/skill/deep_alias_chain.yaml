a0: &a0 [x]
a1: &a1 [*a0]
a2: &a2 [*a1]
a3: &a3 [*a2]
a4: &a4 [*a3]
a5: &a5 [*a4]
a6: &a6 [*a5]
a7: &a7 [*a6]
a8: &a8 [*a7]
a9: &a9 [*a8]
a10: &a10 [*a9]
a11: &a11 [*a10]
a12: &a12 [*a11]
a13: &a13 [*a12]
a14: &a14 [*a13]
a15: &a15 [*a14]
a16: &a16 [*a15]
a17: &a17 [*a16]
a18: &a18 [*a17]
a19: &a19 [*a18]
a20: &a20 [*a19]
a21: &a21 [*a20]
a22: &a22 [*a21]
a23: &a23 [*a22]
a24: &a24 [*a23]
a25: &a25 [*a24]
a26: &a26 [*a25]
a27: &a27 [*a26]
a28: &a28 [*a27]
a29: &a29 [*a28]
a30: &a30 [*a29]
a31: &a31 [*a30]
a32: &a32 [*a31]
a33: &a33 [*a32]
a34: &a34 [*a33]
a35: &a35 [*a34]
a36: &a36 [*a35]
a37: &a37 [*a36]
a38: &a38 [*a37]
a39: &a39 [*a38]
a40: &a40 [*a39]
a41: &a41 [*a40]
a42: &a42 [*a41]
a43: &a43 [*a42]
a44: &a44 [*a43]
a45: &a45 [*a44]
a46: &a46 [*a45]
a47: &a47 [*a46]
a48: &a48 [*a47]
a49: &a49 [*a48]
a50: &a50 [*a49]
a51: &a51 [*a50]
a52: &a52 [*a51]
a53: &a53 [*a52]
a54: &a54 [*a53]
a55: &a55 [*a54]
a56: &a56 [*a55]
a57: &a57 [*a56]
a58: &a58 [*a57]
a59: &a59 [*a58]
a60: &a60 [*a59]
a61: &a61 [*a60]
a62: &a62 [*a61]
a63: &a63 [*a62]
a64: &a64 [*a63]
a65: &a65 [*a64]
a66: &a66 [*a65]
a67: &a67 [*a66]
a68: &a68 [*a67]
a69: &a69 [*a68]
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
    termination: {kind: below, var: v, value: 0.1}
    priority: 0
  t2:
    inputs: [P1]
    outputs: [PF_fail]
    policy: stop
    condition: {kind: skill_elapsed, seconds: 10.0}
    priority: 1
audit: []
