# expect: E-grasp 10:37
# why: a grasp one object lacks: bottles have a 'top' grasp, mugs only 'side'.
template: pick
applies_to: _graspable
start: close_hand
end: done
states:
  close_hand:
    robot:
      hand: {command: close, grasp: object.top}
    transitions:
      - {to: done, when: {hand: grasped}}
  done: {}
