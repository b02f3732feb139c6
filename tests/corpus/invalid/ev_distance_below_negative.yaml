# expect: E-value 12:78
# why: a distance can never fall below -5 mm (nor below 0): the event could never fire.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: a
end: done
states:
  a:
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.grasp_side, below: -5mm}}}
  done: {}
