# expect: E-arity 7:18
# why: 'grasped' takes an object and a hand; the hand is missing.
template: pick
applies_to: _graspable
arguments: {hand: _hand}
pddl:
  precondition: [grasped object]
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
