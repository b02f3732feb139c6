# expect: E-type 10:56
# why: whole_body's yields says whether the chair gives way to a push on the hand: true or false, nothing in between.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    robot:
      whole_body: {enabled: true, x_min: 0.45, yields: sometimes}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
