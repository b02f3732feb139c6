# expect: E-value 10:84
# why: a cone's half angle is between 0 and 90deg; at 95deg it is no cone.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: cone, frame: object.grasp_side, axis: -x, orient: true, half_angle: 95deg}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
