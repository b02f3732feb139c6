# expect: E-ptype 7:29
# why: 'on' takes a _graspable and a _surface; a hand is no surface.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
pddl:
  precondition: [free hand, on object hand]
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
