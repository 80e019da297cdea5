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
audit: []
