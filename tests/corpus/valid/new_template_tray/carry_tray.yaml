# why: a new template, for the new class _tray only.
template: carry_tray
doc: Grasp a tray at its rim and carry it level.
applies_to: _tray
arguments: {surface: _surface, hand: _hand}
parameters: {lift: 5cm}
target: object.grasp_rim
pddl:
  precondition: [free hand, on object surface]
  effect: [grasped object hand, not free hand, not on object surface]
start: approach
end: done
states:
  approach:
    robot: {hand: open, elbow: outward}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}}
    active_constraints:
      - {type: cone, frame: object.grasp_rim, axis: -x, half_angle: 20deg, orient: true}
    transitions:
      - {to: grasp, when: {distance: {from: ee, to: object.grasp_rim, below: 1cm}}}
  grasp:
    robot: {hand: {command: close, grasp: object.rim}}
    effects: [grasped object hand, not free hand, not on object surface]
    transitions:
      - {to: carry, when: {hand: grasped}}
  carry:
    robot: {hand: hold}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}}
    active_constraints:
      - {type: orientation, frame: base, feature: object.centre, lock: [rx, ry], tolerance: 2deg}
      - {type: box, frame: surface.top, min: [-1, -1, $lift], max: [1, 1, 1.0]}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
