# expect: E-matrix 11:58
# why: with inputs: 2 the user command has only x and y; input z does not exist.
template: pick
applies_to: _graspable
inputs: 2
start: approach
end: done
states:
  approach:
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
