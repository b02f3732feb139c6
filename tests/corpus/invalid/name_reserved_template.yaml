# expect: E-reserved 4:11
# expect: E-applies 5:13
# why: a template named after a PDDL keyword ('when'): its action could not be written.
template: when
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: a
end: done
states:
  a:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
