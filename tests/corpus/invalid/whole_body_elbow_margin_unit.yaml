# expect: E-unit 10:62
# why: whole_body's elbow_margin is an angle (from the elbow's joint limit); 20cm is a length.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    robot:
      whole_body: {enabled: true, x_min: 0.45, elbow_margin: 20cm}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
