# expect: E-unit 7:63
# why: a duration given with a length unit.
template: drink_from_mug
applies_to: _mug
arguments: {hand: _hand}
success:
  - near: {from: object.opening, to: mouth, within: 8cm, for: 5cm}
start: sip
end: done
states:
  sip:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
