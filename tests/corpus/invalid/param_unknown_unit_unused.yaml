# expect: E-unit 7:26
# hint: did you mean 'deg'?
# why: a parameter whose unit is not a unit, reported where it is defined though nothing uses it.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
parameters: {tilt_limit: 25dgr}
success: [held: object]
start: a
end: done
states:
  a:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
