# expect: E-value 9:15
# why: a state's max_lead bounds a distance; a negative one bounds nothing.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    max_lead: -5cm
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
