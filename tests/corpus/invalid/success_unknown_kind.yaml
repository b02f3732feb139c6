# expect: E-key 8:5
# hint: did you mean 'lifted'?
# why: a success check of a kind the vocabulary does not have (lift for lifted).
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success:
  - lift: {object: object, by: 3cm}
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
