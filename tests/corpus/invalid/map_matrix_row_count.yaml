# expect: E-matrix 13:11
# why: the matrix A has one row per task DoF (tx ty tz rx ry rz): 5 rows is malformed.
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
          - [1, 0, 0]
          - [0, 1, 0]
          - [0, 0, 1]
          - [0, 0, 0]
          - [0, 0, 0]
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
