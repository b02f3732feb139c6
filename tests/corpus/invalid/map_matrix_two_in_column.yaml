# expect: E-matrix 14:11
# message: column 1 \(input (1|'?x'?)\)
# why: column x has two non-zero elements: one input would drive two task DoFs (not 1-to-1).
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
          - [0.5, 0, 0]
          - [0, 0, 0]
          - [0, 0, 0]
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
