# expect: E-unit 12:67
# why: a parameter holding a force (5N) used where a length is expected; reported where it is used.
template: pick
applies_to: _graspable
parameters: {align_distance: 5N}
start: approach
end: done
states:
  approach:
    transitions:
      - to: done
        when: {distance: {from: ee, to: object.grasp_side, below: $align_distance}}
  done: {}
