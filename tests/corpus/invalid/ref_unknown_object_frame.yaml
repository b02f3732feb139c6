# expect: E-frame 11:29
# hint: did you mean 'grasp_side'?
# why: an object frame no object the template applies to has (grasp_sid); reported once per object, with a did-you-mean.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: cone, frame: object.grasp_sid, axis: -x, half_angle: 25deg}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
