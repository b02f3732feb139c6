# expect: E-reference 8:48
# hint: did you mean 'hand'?
# why: a no_contact allowance names a robot part the robot file does not declare.
template: open_door
applies_to: _door
arguments: {hand: _hand}
success:
  - no_contact: {with: object, allow: [{robot: hnad, on: moving}]}
start: push
end: done
states:
  push:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
