# expect: E-schema 8:7
# why: literals are written 'grasped object hand', not in function-call syntax.
template: pick
applies_to: _graspable
arguments: {hand: _hand}
pddl:
  precondition:
    - free(hand)
start: a
end: done
states:
  a:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
