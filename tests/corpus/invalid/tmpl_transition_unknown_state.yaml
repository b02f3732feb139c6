# expect: E-state 12:13
# hint: did you mean 'lift'?
# why: a transition to a state that does not exist (lfit for lift).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: lift, when: {trigger: true}}
      - to: lfit
        when: {hand: closed}
  lift:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
