template: wave
applies_to: _graspable
arguments: {hand: _hand}
start: up
end: done
states:
  up:
    input_mappings:
      - {type: linear, frame: base, axes: {z: tz}, gain: {translation: 5cm/s}}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
