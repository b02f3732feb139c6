# expect: E-enum 13:36
# hint: YAML writes true (unquoted, lower case) where Python writes True
# why: Python's True, quoted, where YAML's true is meant: the hint says how YAML writes it.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: a
end: done
states:
  a:
    transitions:
      - {to: done, when: {trigger: "True"}}
  done: {}
