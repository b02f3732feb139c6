# expect: E-reference 7:21
# why: 'passed' needs a robot frame that goes through, not a frame of the object.
template: open_door
applies_to: _door
arguments: {hand: _hand}
success:
  - passed: {frame: object.handle, plane: object, past: 30cm, width: object.width}
start: push
end: done
states:
  push:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
