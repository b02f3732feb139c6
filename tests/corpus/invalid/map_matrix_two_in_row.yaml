# expect: E-matrix 13:13
# why: row tx has two non-zero elements: two inputs would drive one task DoF (not 1-to-1).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    input_mappings:
      - type: linear
        frame: base
        matrix:
          - [1, 1, 0]
          - [0, 0, 0]
          - [0, 0, 1]
          - [0, 0, 0]
          - [0, 0, 0]
          - [0, 0, 0]
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
