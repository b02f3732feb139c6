# expect: E-key 13:14
# hint: did you mean 'command'?
# why: a typo inside a union-typed value (hand: a command, or {command, grasp}): the key is named, with did-you-mean, not "mapping is not one of ['open','close','hold']".
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [held: object]
start: a
end: done
states:
  a:
    robot:
      hand: {comand: close}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
