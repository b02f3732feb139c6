# expect: W-unreachable 13:3
# why: a state no transition leads to (a warning: it is dead code, but harmless).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
  # nothing leads here
  retry:
    transitions:
      - {to: done, when: {trigger: true}}
