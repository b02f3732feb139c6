# expect: E-goal 12:7
# why: a goal ends by pressing the trigger, but no transition of its state is on the trigger.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: lift
end: done
states:
  lift:
    user:
      goal: {measure: {height: ee}, by: 8cm}
    transitions:
      - {to: done, when: {timer: 2s}}
  done: {}
