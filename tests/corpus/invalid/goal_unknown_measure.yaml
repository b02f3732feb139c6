# expect: E-key 13:24
# hint: did you mean 'height'?
# why: a goal whose measure is not in the vocabulary (heigth for height).
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: lift
end: done
states:
  lift:
    user:
      goal: {measure: {heigth: ee}, by: 8cm}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
