# expect: E-effect 17:15
# why: a state applies an effect that pddl.effect does not declare, so planning would not know the task does it.
template: pick
applies_to: _graspable
arguments: {hand: _hand}
pddl:
  precondition: [free hand]
  effect: [grasped object hand, not free hand]
start: approach
end: done
states:
  approach:
    effects: [grasped object hand, not free hand]
    transitions:
      - {to: lift, when: {hand: grasped}}
  lift:
    effects: [free hand]
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
