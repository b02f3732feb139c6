# expect: E-sensor 11:42
# hint: did you mean 'tof'?
# why: an event on a sensor the robot does not have (tofu for tof).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {sensor: {name: tofu, below: 3cm}}}
  done: {}
