# expect: E-param 13:67
# hint: did you mean 'align_distance'?
# why: a $parameter that the template does not declare (a typo).
template: pick
applies_to: _graspable
parameters: {align_distance: 5cm}
start: approach
end: done
states:
  approach:
    transitions:
      - to: done
        when: {distance: {from: ee, to: object.grasp_side, below: $align_distanse}}
  done: {}
