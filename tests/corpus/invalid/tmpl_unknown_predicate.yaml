# expect: E-predicate 7:18
# why: a precondition with a predicate that is not in the vocabulary.
template: pick
applies_to: _graspable
arguments: {hand: _hand}
pddl:
  precondition: [holding object hand]
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
