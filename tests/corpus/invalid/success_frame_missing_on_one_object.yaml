# expect: E-frame 7:18
# why: a check names a frame one of the objects lacks (the mug has no tip); named per object.
template: release
applies_to: _container
arguments: {surface: _surface, hand: _hand}
success:
  - near: {from: object.tip, to: mouth, within: 8cm, for: 0.5s}
start: sip
end: done
states:
  sip:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
