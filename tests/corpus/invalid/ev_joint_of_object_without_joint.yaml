# expect: E-reference 11:39
# message: object 'red_mug' \(class _mug\) has no joint
# why: a joint event on an object without a joint (a mug): reported for every such object.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {joint: {of: object, above: 15cm}}}
  done: {}
