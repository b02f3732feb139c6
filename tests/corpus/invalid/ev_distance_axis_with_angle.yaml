# expect: E-value 9:92
# why: an axis measures the offset of a position along it; an angle has no axis to measure along.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions: [{to: done, when: {distance: {from: ee, to: object, measure: angle, axis: z, below: 5deg}}}]
  done: {}
