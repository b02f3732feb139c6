# expect: E-dead-end 13:3
# why: once in 'stuck' the task can never finish: no path leads from it to the end state.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
      - {to: stuck, when: {hand: empty}}
  done: {}
  stuck:
    transitions:
      - {to: stuck, when: {timer: 1s}}
