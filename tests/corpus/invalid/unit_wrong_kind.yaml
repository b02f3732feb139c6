# expect: E-unit 11:67
# why: '2s' is a duration, but a distance threshold is a length.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - to: done
        when: {distance: {from: ee, to: object.grasp_side, below: 2s}}
  done: {}
