# expect: E-value 10:62
# why: whole_body's elbow_margin is how near the elbow may come to its limit before the chair backs away: a negative margin means nothing.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    robot:
      whole_body: {enabled: true, x_min: 0.45, elbow_margin: -20deg}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
