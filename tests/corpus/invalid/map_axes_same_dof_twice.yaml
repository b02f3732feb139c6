# expect: E-matrix 10:58
# why: inputs x and z both drive tx (one with a sign): a task DoF is driven by at most one input.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: -tx}}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
