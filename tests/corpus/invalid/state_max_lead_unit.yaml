# expect: E-unit 9:15
# why: max_lead is a length; an angle is no length.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    max_lead: 10deg
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
