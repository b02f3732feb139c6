# expect: E-reference 12:21
# why: a state opens a gate of the robot's workspace boundaries; one no boundary file declares
# is a typo, found with a suggestion.
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
success: [{held: object}]
start: approach
end: done
states:
  approach:
    robot: {gates: [mouht]}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
