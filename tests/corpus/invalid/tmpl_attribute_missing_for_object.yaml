# expect: E-attribute 11:58
# message: object 'red_mug' \(class _mug\)
# why: an attribute one object the template applies to lacks (mugs have no neck_radius).
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: cylinder, frame: object, axis: z, radius: object.neck_radius}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
