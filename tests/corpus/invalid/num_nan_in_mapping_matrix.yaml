# expect: E-value 12:47
# why: NaN in a mapping matrix (YAML's .nan): no number sctkit reads may be non-finite.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: a
end: done
states:
  a:
    input_mappings:
      - {type: linear, frame: base, matrix: [[.nan, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0]]}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
