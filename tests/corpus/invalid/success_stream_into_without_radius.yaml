# expect: E-attribute 7:38
# why: a stream into an object that has no radius to land within, and no 'within' given.
template: pour
applies_to: _bottle
arguments: {surface: _surface, hand: _hand}
success:
  - stream: {from: object.tip, into: surface.top, for: 1s}
start: tilt
end: done
states:
  tilt:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
