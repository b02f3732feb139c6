# expect: E-frame 12:30
# message: object 'table' \(class _table\)
# why: a frame of an argument is checked for every object the argument could be bound to: no surface has a 'rim'.
template: pick
applies_to: _graspable
arguments: {surface: _surface}
start: approach
end: done
states:
  approach:
    active_constraints:
      - {type: plane, frame: surface.rim, normal: z}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
