# The hostile-input corpus: one case per input file (tests/test_hostile_corpus.py).
# Written by tests/hostile/make_corpus.py; an entry added by hand (with its file) is
# kept when the script runs again. Fields: input (the file or folder, relative to
# tests/hostile), argv ({input} is its name in the test's folder; support files lie
# beside it), exit, message (fragments of stderr; the input's name is expected too),
# output (must not exist afterwards), xfail (a strict xfail, with its reason).
cases:
- id: skill/empty
  input: skill/empty.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - the file is empty
- id: skill/comments_only
  input: skill/comments_only.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - the file is empty
- id: skill/latin1
  input: skill/latin1.yaml
  argv:
  - net
  - export
  - '{input}'
  - --format
  - png
  - -o
  - out.png
  exit: 2
  message:
  - not UTF-8 text
  output: out.png
- id: skill/utf16_bom
  input: skill/utf16_bom.yaml
  argv:
  - net
  - export
  - '{input}'
  - -o
  - out.pnml
  exit: 2
  message:
  - not UTF-8
  - UTF-16 byte-order mark
  output: out.pnml
- id: skill/utf16_le_no_bom
  input: skill/utf16_le_no_bom.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'unacceptable character #x0000'
- id: skill/nul_byte
  input: skill/nul_byte.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'unacceptable character #x0000'
- id: skill/control_character
  input: skill/control_character.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'unacceptable character #x0007'
- id: skill/utf32
  input: skill/utf32.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not UTF-8 text
- id: skill/binary
  input: skill/binary.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not UTF-8 text
  - byte 0x80 at offset 128
- id: skill/gzip
  input: skill/gzip.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - not UTF-8 text
- id: skill/top_level_list
  input: skill/top_level_list.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - '(top level): expected a mapping, got list'
- id: skill/top_level_string
  input: skill/top_level_string.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - '(top level): expected a mapping, got str'
- id: skill/top_level_null
  input: skill/top_level_null.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - '(top level): expected a mapping, got NoneType'
- id: skill/top_level_number
  input: skill/top_level_number.yaml
  argv:
  - net
  - export
  - '{input}'
  - -o
  - out.dot
  exit: 2
  message:
  - '(top level): expected a mapping, got int'
  output: out.dot
- id: skill/two_documents
  input: skill/two_documents.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
  - expected a single document
- id: skill/not_yaml
  input: skill/not_yaml.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
- id: skill/tab_indent
  input: skill/tab_indent.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
  - '''\t'''
- id: skill/unclosed_quote
  input: skill/unclosed_quote.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
- id: skill/pnml_given_as_skill
  input: skill/pnml_given_as_skill.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - '(top level): expected a mapping, got str'
- id: skill/unknown_top_key
  input: skill/unknown_top_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - (top level).colour
- id: skill/missing_name
  input: skill/missing_name.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'name: missing'
- id: skill/name_with_space
  input: skill/name_with_space.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'name: expected a name'
- id: skill/wrong_format
  input: skill/wrong_format.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - 'format: must be'
- id: skill/format_version_2
  input: skill/format_version_2.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - reads version 1, got 2
- id: skill/format_version_text
  input: skill/format_version_text.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - got '1'
- id: skill/description_number
  input: skill/description_number.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'description: expected text, got 42'
- id: skill/state_not_a_list
  input: skill/state_not_a_list.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'state: expected a list'
- id: skill/state_duplicate
  input: skill/state_duplicate.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'state[2]: duplicate name'
- id: skill/state_bad_name
  input: skill/state_bad_name.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'state[1]: expected a name'
- id: skill/control_mapping
  input: skill/control_mapping.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'control: expected a list'
- id: skill/places_missing
  input: skill/places_missing.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places: expected a non-empty mapping'
- id: skill/places_empty
  input: skill/places_empty.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places: expected a non-empty mapping'
- id: skill/place_bad_name
  input: skill/place_bad_name.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P 1: expected a name'
- id: skill/place_name_number
  input: skill/place_name_number.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.1: expected a name'
- id: skill/place_unknown_key
  input: skill/place_unknown_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P1.colour: unknown'
- id: skill/place_is_a_list
  input: skill/place_is_a_list.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P1: expected'
- id: skill/tokens_negative
  input: skill/tokens_negative.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - 'places.P0.tokens: must be >= 0'
- id: skill/tokens_float
  input: skill/tokens_float.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P0.tokens: expected an integer'
- id: skill/tokens_nan
  input: skill/tokens_nan.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P0.tokens: expected an integer'
- id: skill/tokens_bool
  input: skill/tokens_bool.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P0.tokens: expected an integer'
- id: skill/tokens_5000_digits
  input: skill/tokens_5000_digits.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'P0.tokens: an integer of 5,'
- id: skill/tokens_30_digits
  input: skill/tokens_30_digits.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - must be at most 1,000,
- id: skill/no_initial_token
  input: skill/no_initial_token.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - no place holds an initial token
- id: skill/role_unknown
  input: skill/role_unknown.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.PF_fail.role: must be one of'
- id: skill/no_success_place
  input: skill/no_success_place.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - no terminal place with role
- id: skill/too_many_places
  input: skill/too_many_places.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - at most 1,000 places, got 1,005
- id: skill/transitions_missing
  input: skill/transitions_missing.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions:'
- id: skill/transition_not_mapping
  input: skill/transition_not_mapping.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't2:'
- id: skill/transition_unknown_key
  input: skill/transition_unknown_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't2.speed: unkn'
- id: skill/transition_named_as_place
  input: skill/transition_named_as_place.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions.P1: name already used'
- id: skill/inputs_missing
  input: skill/inputs_missing.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions.t0.inputs: missing'
- id: skill/inputs_empty
  input: skill/inputs_empty.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't0.inputs: a transition needs at'
- id: skill/input_to_nowhere
  input: skill/input_to_nowhere.yaml
  argv:
  - net
  - export
  - '{input}'
  - -o
  - out.dot
  exit: 2
  message:
  - 't0.inputs: unknown place ''P9'''
  output: out.dot
- id: skill/output_to_nowhere
  input: skill/output_to_nowhere.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.outputs: unkn'
- id: skill/inputs_a_number
  input: skill/inputs_a_number.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't0.inputs: expected a list of places'
- id: skill/arc_weight_zero
  input: skill/arc_weight_zero.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't0.inputs.P0: must be >= 1'
- id: skill/arc_weight_huge
  input: skill/arc_weight_huge.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - must be at most
- id: skill/arc_weight_float
  input: skill/arc_weight_float.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't0.inputs.P0: expected an'
- id: skill/terminal_as_input
  input: skill/terminal_as_input.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - place 'PF_ok' is terminal
- id: skill/cycle_without_success
  input: skill/cycle_without_success.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - no terminal place with role 'success'
- id: skill/fire_prob_above_one
  input: skill/fire_prob_above_one.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.fire_prob: must be in'
- id: skill/fire_prob_negative
  input: skill/fire_prob_negative.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.fire_prob: must be in'
- id: skill/fire_prob_nan
  input: skill/fire_prob_nan.yaml
  argv:
  - net
  - export
  - '{input}'
  - -o
  - out.pnml
  exit: 2
  message:
  - 't1.fire_prob: expected a finite'
  output: out.pnml
- id: skill/fire_prob_400_digits
  input: skill/fire_prob_400_digits.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions.t1.fire_prob: an integer of 400 characters'
- id: skill/fire_prob_text
  input: skill/fire_prob_text.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.fire_prob: expected a numb'
- id: skill/fire_prob_date
  input: skill/fire_prob_date.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - datetime.date
- id: skill/fire_prob_binary
  input: skill/fire_prob_binary.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.fire_prob: exp'
- id: skill/form_unknown
  input: skill/form_unknown.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.form: must be one of'
- id: skill/policy_empty
  input: skill/policy_empty.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.policy: expected a policy name'
- id: skill/duration_zero
  input: skill/duration_zero.yaml
  argv:
  - net
  - export
  - '{input}'
  - --format
  - png
  - -o
  - out.png
  exit: 2
  message:
  - 't1.duration: must be in (0, inf)'
  output: out.png
- id: skill/priority_float
  input: skill/priority_float.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.priority: expected an integer'
- id: skill/priority_huge
  input: skill/priority_huge.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.priority: must be at'
- id: skill/condition_a_word
  input: skill/condition_a_word.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.condition: expected a mapping'
- id: skill/condition_kind_unknown
  input: skill/condition_kind_unknown.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - t1.condition.kind
- id: skill/condition_kind_list
  input: skill/condition_kind_list.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions.t1.condition.kind: must be one of'
  - got ['above']
- id: skill/termination_kind_mapping
  input: skill/termination_kind_mapping.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'transitions.t1.termination.kind: must be one of'
  - 'got {''a'': 1}'
- id: skill/condition_no_kind
  input: skill/condition_no_kind.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'condition.kind: must'
- id: skill/condition_missing_value
  input: skill/condition_missing_value.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'value: missing'
- id: skill/condition_unknown_var
  input: skill/condition_unknown_var.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - '''y'''
- id: skill/condition_extra_key
  input: skill/condition_extra_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.condition.low: unknown'
- id: skill/between_reversed
  input: skill/between_reversed.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - low
- id: skill/elapsed_negative
  input: skill/elapsed_negative.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't2.condition.seconds: must be'
- id: skill/all_of_mapping
  input: skill/all_of_mapping.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'condition.of:'
- id: skill/not_of_list
  input: skill/not_of_list.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.condition.of: expected'
- id: skill/prototype_lengths
  input: skill/prototype_lengths.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'condition.center: expected 2 values'
- id: skill/prototype_tolerance
  input: skill/prototype_tolerance.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'condition.tolerance[0]: must be in'
- id: skill/prototype_duplicate_vars
  input: skill/prototype_duplicate_vars.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'condition.vars: names must be unique'
- id: skill/termination_bad
  input: skill/termination_bad.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 't1.termination.kind: must be one of'
- id: skill/not_nested_200_flow
  input: skill/not_nested_200_flow.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - brackets nested deeper than 64
- id: skill/not_nested_70_block
  input: skill/not_nested_70_block.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - nested deeper than 64 levels
- id: skill/audit_mapping
  input: skill/audit_mapping.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'audit: expected a list of records'
- id: skill/audit_record_junk
  input: skill/audit_record_junk.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'audit[0]: expected a'
- id: skill/duplicate_top_key
  input: skill/duplicate_top_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'name: duplicate name (lines 3 and 35)'
- id: skill/duplicate_place
  input: skill/duplicate_place.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P0: duplicate name'
- id: skill/duplicate_transition
  input: skill/duplicate_transition.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - 'transitions.t1: duplicate name'
- id: skill/duplicate_in_flow
  input: skill/duplicate_in_flow.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - 'places.P1.role: duplicate name'
- id: skill/alias_bomb_9_levels
  input: skill/alias_bomb_9_levels.yaml
  argv:
  - net
  - export
  - '{input}'
  - -o
  - out.pnml
  exit: 2
  message:
  - at most 100,000 are allowed
  output: out.pnml
- id: skill/recursive_alias
  input: skill/recursive_alias.yaml
  argv:
  - net
  - show
  - '{input}'
  exit: 2
  message:
  - a recursive alias
- id: skill/deep_alias_chain
  input: skill/deep_alias_chain.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - levels through its aliases
- id: skill/deep_block_mappings
  input: skill/deep_block_mappings.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - nested deeper than 64 levels
- id: skill/deep_flow_lists
  input: skill/deep_flow_lists.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - brackets nested deeper
- id: skill/undefined_alias
  input: skill/undefined_alias.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
  - nowhere
- id: skill/python_tag
  input: skill/python_tag.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
  - python/object/apply
- id: skill/unhashable_key
  input: skill/unhashable_key.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
  - unhashable key
- id: skill/merge_of_scalars
  input: skill/merge_of_scalars.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - not valid YAML
- id: skill/a_directory
  input: skill/a_directory.yaml
  argv:
  - net
  - validate
  - '{input}'
  exit: 2
  message:
  - is a directory
- id: skill/learn_places_missing
  input: skill/learn_places_missing.yaml
  argv:
  - learn
  - '{input}'
  - pendulum_demos.h5
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'places: expected a non-empty'
  output: run
  support:
  - support/pendulum_demos.h5
- id: skill/learn_binary
  input: skill/learn_binary.yaml
  argv:
  - learn
  - '{input}'
  - pendulum_demos.h5
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - not UTF-8 text
  output: run
  support:
  - support/pendulum_demos.h5
- id: skill/learn_alias_bomb
  input: skill/learn_alias_bomb.yaml
  argv:
  - learn
  - '{input}'
  - pendulum_demos.h5
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - at most 100,000 are allowed
  output: run
  support:
  - support/pendulum_demos.h5
- id: pnml/empty
  input: pnml/empty.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/not_xml
  input: pnml/not_xml.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/truncated
  input: pnml/truncated.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/binary
  input: pnml/binary.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not UTF-8 text
  output: out.yaml
- id: pnml/latin1
  input: pnml/latin1.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not UTF-8
  output: out.yaml
- id: pnml/utf16_bom
  input: pnml/utf16_bom.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - UTF-16 byte-order mark
  output: out.yaml
- id: pnml/wrong_root
  input: pnml/wrong_root.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - expected <pnml> with a <net>
  output: out.yaml
- id: pnml/no_net
  input: pnml/no_net.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - expected <pnml> with a <net> element
  output: out.yaml
- id: pnml/empty_net
  input: pnml/empty_net.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places: expected a non-'
  output: out.yaml
- id: pnml/unbound_prefix
  input: pnml/unbound_prefix.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  - unbound
  output: out.yaml
- id: pnml/xxe_text
  input: pnml/xxe_text.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/xxe_attribute
  input: pnml/xxe_attribute.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - external entity
  output: out.yaml
- id: pnml/billion_laughs
  input: pnml/billion_laughs.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  - amplification
  output: out.yaml
- id: pnml/external_dtd
  input: pnml/external_dtd.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places: expected a non-empty'
  output: out.yaml
- id: pnml/nul_character_reference
  input: pnml/nul_character_reference.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/arc_to_nowhere
  input: pnml/arc_to_nowhere.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'arcs.a3: must join a place'
  output: out.yaml
- id: pnml/arc_from_nowhere
  input: pnml/arc_from_nowhere.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'arcs.a0: must join a place'
  output: out.yaml
- id: pnml/arc_place_to_place
  input: pnml/arc_place_to_place.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - arcs.a1
  output: out.yaml
- id: pnml/arc_without_source
  input: pnml/arc_without_source.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'arcs.a2: must join'
  output: out.yaml
- id: pnml/inscription_zero
  input: pnml/inscription_zero.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 't0.inputs.p0: must be >= 1'
  output: out.yaml
- id: pnml/inscription_text
  input: pnml/inscription_text.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'arcs.a0.inscription: expected an integer'
  output: out.yaml
- id: pnml/marking_text
  input: pnml/marking_text.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places.p0.initialMarking: expected an integer, got ''one'''
  output: out.yaml
- id: pnml/marking_negative
  input: pnml/marking_negative.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places.p0.tokens: must be >= 0'
  output: out.yaml
- id: pnml/marking_float
  input: pnml/marking_float.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places.p0.initialMarking: expected an integer'
  output: out.yaml
- id: pnml/marking_40_digits
  input: pnml/marking_40_digits.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'initialMarking: expected an integer of at most 1,000,000,000, got 40 digits'
  output: out.yaml
- id: pnml/marking_ten_billion
  input: pnml/marking_ten_billion.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'initialMarking: must be at most 1,000,000,000'
  output: out.yaml
- id: pnml/no_marking
  input: pnml/no_marking.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places: no place holds an initial token'
  output: out.yaml
- id: pnml/place_without_id
  input: pnml/place_without_id.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places: a <place> without an id'
  output: out.yaml
- id: pnml/transition_without_id
  input: pnml/transition_without_id.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions: a <transition> without an id'
  output: out.yaml
- id: pnml/duplicate_place_id
  input: pnml/duplicate_place_id.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places.p1: duplicate id'
  output: out.yaml
- id: pnml/place_and_transition_same_id
  input: pnml/place_and_transition_same_id.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.p1: duplicate id'
  output: out.yaml
- id: pnml/reference_place
  input: pnml/reference_place.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'referencePlace ''r0'': reference nodes are not supported'
  output: out.yaml
- id: pnml/no_sink
  input: pnml/no_sink.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - no terminal place with role 'success'
  output: out.yaml
- id: pnml/net_id_with_space
  input: pnml/net_id_with_space.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'name: expected a name'
  output: out.yaml
- id: pnml/final_marking_nowhere
  input: pnml/final_marking_nowhere.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'finalmarkings.ghost: names no place'
  output: out.yaml
- id: pnml/final_marking_text
  input: pnml/final_marking_text.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'finalmarkings.done: expected an integer'
  output: out.yaml
- id: pnml/tool_fire_prob_text
  input: pnml/tool_fire_prob_text.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.fire_prob: expected a number, got ''likely'''
  output: out.yaml
- id: pnml/tool_fire_prob_nan
  input: pnml/tool_fire_prob_nan.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - expected a finite
  output: out.yaml
- id: pnml/tool_condition_not_json
  input: pnml/tool_condition_not_json.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition: expected JSON'
  output: out.yaml
- id: pnml/tool_condition_nested_2000
  input: pnml/tool_condition_nested_2000.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition: JSON nested deeper than 60'
  output: out.yaml
- id: pnml/tool_condition_not_100_deep
  input: pnml/tool_condition_not_100_deep.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition: JSON nested deeper than 60'
  output: out.yaml
- id: pnml/tool_condition_kind_list
  input: pnml/tool_condition_kind_list.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition.kind: must be one of'
  output: out.yaml
- id: pnml/tool_condition_5000_digits
  input: pnml/tool_condition_5000_digits.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition: expected JSON'
  output: out.yaml
- id: pnml/tool_condition_unknown_kind
  input: pnml/tool_condition_unknown_kind.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'transitions.t1.condition.kind: must be one of'
  output: out.yaml
- id: pnml/tool_role_unknown
  input: pnml/tool_role_unknown.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places.done.role: must be one of'
  output: out.yaml
- id: pnml/tool_audit_not_list
  input: pnml/tool_audit_not_list.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'audit: expected a list of records'
  output: out.yaml
- id: pnml/too_many_places
  input: pnml/too_many_places.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - 'places: a skill net holds at most 1,000'
  output: out.yaml
- id: pnml/skill_yaml_given_as_pnml
  input: pnml/skill_yaml_given_as_pnml.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - not well-formed XML
  output: out.yaml
- id: pnml/a_directory
  input: pnml/a_directory.pnml
  argv:
  - net
  - import
  - '{input}'
  - -o
  - out.yaml
  exit: 2
  message:
  - is a directory
  output: out.yaml
- id: hdf5/not_hdf5
  input: hdf5/not_hdf5.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - not an HDF5 file
  output: run
- id: hdf5/empty_file
  input: hdf5/empty_file.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - not an HDF5 file
  output: run
- id: hdf5/truncated
  input: hdf5/truncated.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - not an HDF5 file
  output: run
- id: hdf5/signature_only
  input: hdf5/signature_only.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - not an HDF5 file
  output: run
- id: hdf5/no_format
  input: hdf5/no_format.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - attribute 'format' must be
  output: run
- id: hdf5/wrong_format
  input: hdf5/wrong_format.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - '''format'' must'
  output: run
- id: hdf5/format_version_2
  input: hdf5/format_version_2.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - format_version 2
  output: run
- id: hdf5/no_state_names
  input: hdf5/no_state_names.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - '''state_names'''
  output: run
- id: hdf5/state_names_not_json
  input: hdf5/state_names_not_json.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - expected JSON
  output: run
- id: hdf5/state_names_duplicate
  input: hdf5/state_names_duplicate.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'state_names: names must be unique'
  output: run
- id: hdf5/unexpected_group
  input: hdf5/unexpected_group.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - unexpected group 'junk'
  output: run
- id: hdf5/missing_times
  input: hdf5/missing_times.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000: missing dataset ''times'''
  output: run
- id: hdf5/missing_success
  input: hdf5/missing_success.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - missing attribute 'success'
  output: run
- id: hdf5/states_1d
  input: hdf5/states_1d.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.states:'
  output: run
- id: hdf5/states_5_columns
  input: hdf5/states_5_columns.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demos[0].states: expected 6 columns, got 5'
  output: run
- id: hdf5/states_text
  input: hdf5/states_text.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - states
  output: run
- id: hdf5/states_nan
  input: hdf5/states_nan.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'states: expected'
  output: run
- id: hdf5/states_complex
  input: hdf5/states_complex.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.states: expected real numbers, got complex'
  output: run
- id: hdf5/times_inf
  input: hdf5/times_inf.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.times: expected finite values'
  output: run
- id: hdf5/times_not_increasing
  input: hdf5/times_not_increasing.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.times: must be strictly increasing'
  output: run
- id: hdf5/times_empty
  input: hdf5/times_empty.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - at least one step, got 0
  output: run
- id: hdf5/controls_short
  input: hdf5/controls_short.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.controls: expected 6 rows (one per time), got 4'
  output: run
- id: hdf5/transition_float
  input: hdf5/transition_float.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.transition: expected an integer array'
  output: run
- id: hdf5/transition_out_of_range
  input: hdf5/transition_out_of_range.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'transition: index 9 is out of range for 6 transitions'
  output: run
- id: hdf5/transition_below_minus_1
  input: hdf5/transition_below_minus_1.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.transition: indices must be >= -1, got -5'
  output: run
- id: hdf5/score_above_one
  input: hdf5/score_above_one.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.score: must be in'
  output: run
- id: hdf5/metadata_not_json
  input: hdf5/metadata_not_json.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.metadata: expected JSON'
  output: run
- id: hdf5/extras_wrong_length
  input: hdf5/extras_wrong_length.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.extras.ctx: expected first axis of length 6'
  output: run
- id: hdf5/demo_is_a_dataset
  input: hdf5/demo_is_a_dataset.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000: expected a group of datasets, got a Dataset'
  output: run
- id: hdf5/states_a_group
  input: hdf5/states_a_group.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.states: expected a dataset, got a Group'
  output: run
- id: hdf5/extras_a_dataset
  input: hdf5/extras_a_dataset.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.extras: expected a group of datasets'
  output: run
- id: hdf5/times_dangling_link
  input: hdf5/times_dangling_link.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.times: a link to ''/nowhere'', which is not in the file'
  output: run
- id: hdf5/times_external_link
  input: hdf5/times_external_link.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.times: a link to ''/etc/passwd'''
  output: run
- id: hdf5/demo_dangling_link
  input: hdf5/demo_dangling_link.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00001: a link to ''/gone'', which is not in the file'
  output: run
- id: hdf5/states_declared_huge
  input: hdf5/states_declared_huge.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.states: declares 48,000,000,000,000 bytes'
  - more than the file
  output: run
- id: hdf5/transition_wraps_int16
  input: hdf5/transition_wraps_int16.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.transition: indices must be <= 32767, got 4294967296'
  output: run
- id: hdf5/success_text
  input: hdf5/success_text.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.success: expected true or false, got ''false'''
  output: run
- id: hdf5/score_text
  input: hdf5/score_text.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.score: expected a real number, got ''high'''
  output: run
- id: hdf5/seed_text
  input: hdf5/seed_text.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.seed: expected an integer'
  output: run
- id: hdf5/metadata_nested_2000
  input: hdf5/metadata_nested_2000.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - 'demo_00000.metadata: expected JSON'
  output: run
- id: hdf5/format_version_array
  input: hdf5/format_version_array.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - format_version array([1, 1]) is not supported
  output: run
- id: hdf5/task_not_text
  input: hdf5/task_not_text.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - attribute 'task' must be text
  output: run
- id: hdf5/empty_set
  input: hdf5/empty_set.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - successful demonstration
  output: run
- id: hdf5/no_failure
  input: hdf5/no_failure.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - no failed one among 2
  output: run
- id: hdf5/no_success
  input: hdf5/no_success.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - successful
  output: run
- id: hdf5/another_task
  input: hdf5/another_task.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - nunchaku
  output: run
- id: hdf5/state_names_of_another_skill
  input: hdf5/state_names_of_another_skill.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - state_names
  output: run
- id: hdf5/transition_names_of_another_skill
  input: hdf5/transition_names_of_another_skill.h5
  argv:
  - learn
  - pendulum_swingup
  - '{input}'
  - --task
  - pendulum
  - -o
  - run
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - transition_names
  output: run
- id: csv/empty
  input: csv/empty.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - empty file, expected a header row
  output: out.csv
- id: csv/header_only
  input: csv/header_only.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - no samples after the header
  output: out.csv
- id: csv/blank_lines_only
  input: csv/blank_lines_only.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 1: no column ''t'''
  output: out.csv
- id: csv/no_t_column
  input: csv/no_t_column.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 1: no column ''t'''
  output: out.csv
- id: csv/only_t_column
  input: csv/only_t_column.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 1: expected at least one channel'
  output: out.csv
- id: csv/duplicate_column
  input: csv/duplicate_column.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - '''joint_a'' appears twice'
  output: out.csv
- id: csv/empty_column_name
  input: csv/empty_column_name.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - column 3 has an empty name
  output: out.csv
- id: csv/non_numeric
  input: csv/non_numeric.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 4, column ''joint_a'': expected a number'
  output: out.csv
- id: csv/nan_cell
  input: csv/nan_cell.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 5, column ''joint_a'': expected a finite'
  output: out.csv
- id: csv/inf_cell
  input: csv/inf_cell.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 6, column ''joint_b'': expected a finite'
  output: out.csv
- id: csv/empty_cell
  input: csv/empty_cell.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 3, column ''joint_a'': empty cell'
  output: out.csv
- id: csv/time_goes_back
  input: csv/time_goes_back.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 7, column ''t'': time stamps must'
  output: out.csv
- id: csv/duplicate_time
  input: csv/duplicate_time.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - line 4, column 't'
  output: out.csv
- id: csv/ragged_short
  input: csv/ragged_short.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 5: expected 3 cells, got 2'
  output: out.csv
- id: csv/ragged_long
  input: csv/ragged_long.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 5: expected 3 cells, got 4'
  output: out.csv
- id: csv/binary
  input: csv/binary.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'not UTF-8 text: byte 0x80 at offset 127'
  output: out.csv
- id: csv/latin1
  input: csv/latin1.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - not UTF-8 text
  output: out.csv
- id: csv/utf16
  input: csv/utf16.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'not UTF-8 text: byte 0xff at offset 0'
  output: out.csv
- id: csv/semicolons
  input: csv/semicolons.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 1: no column ''t'''
  output: out.csv
- id: csv/time_text
  input: csv/time_text.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - 'line 3, column ''t'': expected a number'
  output: out.csv
- id: csv/a_directory
  input: csv/a_directory.csv
  argv:
  - filter
  - '{input}'
  - -o
  - out.csv
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - directory
  output: out.csv
- id: paths/net_export_through_a_file
  input: paths/net_export_through_a_file
  argv:
  - net
  - export
  - pendulum_swingup
  - -o
  - '{input}/out.pnml'
  exit: 2
  message: []
  output: '{input}/out.pnml'
- id: paths/net_import_through_a_file
  input: paths/net_import_through_a_file
  argv:
  - net
  - import
  - plain_net.pnml
  - -o
  - '{input}/out.yaml'
  exit: 2
  message: []
  output: '{input}/out.yaml'
  support:
  - support/plain_net.pnml
- id: paths/filter_through_a_file
  input: paths/filter_through_a_file
  argv:
  - filter
  - capture.csv
  - -o
  - '{input}/out.csv'
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - '--output: cannot write'
  - is a file, not a folder
  output: '{input}/out.csv'
  support:
  - support/capture.csv
- id: paths/filter_deeper_through_a_file
  input: paths/filter_deeper_through_a_file
  argv:
  - filter
  - capture.csv
  - -o
  - '{input}/sub/out.csv'
  - --rate-in
  - '30'
  - --delay
  - '0.033'
  exit: 2
  message:
  - '--output: cannot write'
  - is a file, not a folder
  output: '{input}/sub/out.csv'
  support:
  - support/capture.csv
- id: paths/record_through_a_file
  input: paths/record_through_a_file
  argv:
  - record
  - pendulum
  - --demos
  - '1'
  - --seed
  - '0'
  - -o
  - '{input}/demos.h5'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message:
  - '--output: cannot write'
  - is a file, not a folder
  output: '{input}/demos.h5'
- id: paths/learn_through_a_file
  input: paths/learn_through_a_file
  argv:
  - learn
  - pendulum_swingup
  - pendulum_demos.h5
  - --task
  - pendulum
  - -o
  - '{input}/run'
  - --max-trials
  - '1'
  - --workers
  - '1'
  - --no-progress
  exit: 2
  message: []
  output: '{input}/run'
  support:
  - support/pendulum_demos.h5
- id: run/report_summary_nested
  input: run/report_summary_nested
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'summary.json: JSON nested too deeply'
- id: run/report_summary_not_utf8
  input: run/report_summary_not_utf8
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'summary.json: not UTF-8'
- id: run/report_config_nested
  input: run/report_config_nested
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'config.json: JSON nested too deeply'
- id: run/report_trials_nested
  input: run/report_trials_nested
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'trials.jsonl: line 2: not valid JSON (nested too deeply)'
- id: run/report_trials_not_an_object
  input: run/report_trials_not_an_object
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'trials.jsonl: line 2: expected a JSON object, got list'
- id: run/report_trials_missing_field
  input: run/report_trials_missing_field
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'trials.jsonl: line 1: field ''graded_success'': expected bool, missing'
- id: run/report_evaluation_nested
  input: run/report_evaluation_nested
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'evaluation.jsonl: line 2: not valid JSON (nested too deeply)'
- id: run/report_evaluation_not_utf8
  input: run/report_evaluation_not_utf8
  argv:
  - report
  - '{input}'
  exit: 2
  message:
  - 'evaluation.jsonl: line 2: not UTF-8'
