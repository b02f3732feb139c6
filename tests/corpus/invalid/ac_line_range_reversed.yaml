# expect: E-value 10:64
# why: a range is [lower, upper] with lower < upper; [0, -12cm] is reversed.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: line, frame: object.grasp_side, axis: x, range: [0, -12cm]}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
