# expect: E-reference 11:29
# hint: did you mean 'mouth'?
# why: a frame that is neither a robot frame nor a bound name (mouht for mouth).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: cone, frame: mouht, axis: x, half_angle: 30deg}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
