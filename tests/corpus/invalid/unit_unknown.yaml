# expect: E-unit 11:67
# why: '3furlong' has a unit sctkit does not know.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - to: done
        when: {distance: {from: ee, to: object.grasp_side, below: 3furlong}}
  done: {}
