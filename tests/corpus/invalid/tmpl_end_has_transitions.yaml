# expect: E-end 13:7
# why: reaching the end state finishes the task, so it cannot have transitions.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done:
    transitions:
      - {to: approach, when: {trigger: true}}
