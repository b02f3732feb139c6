# expect: W-effect 8:33
# why: a declared PDDL effect that no state applies (a warning: the world state would drift from the plan).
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
    effects: [grasped object hand]
    transitions:
      - {to: done, when: {hand: grasped}}
  done: {}
