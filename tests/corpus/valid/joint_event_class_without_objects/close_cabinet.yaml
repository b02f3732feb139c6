template: close_cabinet
applies_to: _cabinet
arguments: {hand: _hand}
pddl:
  precondition: [free hand, open object]
  effect: [not open object]
start: push
end: done
states:
  push:
    robot: {hand: open}
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x}
    effects: [not open object]
    transitions:
      - {to: done, when: {joint: {of: object, below: 1cm}}}
  done: {}
