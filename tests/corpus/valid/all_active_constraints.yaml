# why: every active-constraint type (plane, line, cone, cylinder, arc, box, sphere, orientation),
# with units, $parameters, object.attribute references and static and dynamic feature frames.
# It replaces the bundled 'pick' and is instantiated for every graspable object.
template: pick
doc: Pick, walking through one state per kind of active constraint.
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
parameters:
  cone_angle: 25deg
  back_off: -12cm
  tolerance: 2deg
target: object.grasp_side
autostart: {distance: 20cm, residual: 0.05}
pddl:
  precondition: [free hand, on object surface]
  effect: [grasped object hand, not free hand, not on object surface]
start: cone
end: done
states:
  cone:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: cone, frame: object.grasp_side, axis: -x, half_angle: $cone_angle, orient: true}
    transitions:
      - {to: line, when: {distance: {from: ee, to: object.grasp_side, below: 5cm}}}
  line:
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 3cm/s}}
    active_constraints:
      - {type: line, frame: object.grasp_side, axis: x, range: [$back_off, 0]}
      - {type: orientation, frame: object.grasp_side, lock: [rx, ry, rz], tolerance: $tolerance}
    transitions:
      - {to: cylinder, when: {trigger: true}}
  cylinder:
    doc: Circle the object at the grasp distance, facing its axis.
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty}}
    active_constraints:
      - {type: cylinder, frame: object, axis: z, radius: object.radius, range: [0, object.height]}
    transitions:
      - {to: arc, when: {trigger: true}}
  arc:
    doc: Swing around the object's axis at its radius, within 45deg either side of the front.
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty}}
    active_constraints:
      - {type: arc, frame: object, axis: z, radius: object.radius, range: [-45deg, 45deg]}
    transitions:
      - {to: plane, when: {trigger: true}}
  plane:
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty}}
    active_constraints:
      - {type: plane, frame: surface.top, normal: z, offset: 10cm}
      - type: box
        frame: surface.top
        min: [-30cm, -50cm, 0]
        max: [30cm, 50cm, 40cm]
    transitions:
      - {to: close_hand, when: {trigger: true}}
  close_hand:
    robot:
      hand: {command: close, grasp: object.side}
    effects: [grasped object hand, not free hand, not on object surface]
    transitions:
      - {to: sphere, when: {hand: grasped}}
      - {to: cone, when: {hand: empty}}
  sphere:
    doc: Lift within a sphere around where the object stood, upright; a dynamic feature frame.
    robot: {hand: hold}
    input_mappings:
      - {type: linear, frame: base, axes: {z: tz}, gain: {translation: 4cm/s}}
    active_constraints:
      - {type: sphere, frame: surface.top, radius: 0.6, inside: true}
      - type: orientation
        frame: base
        feature: {frame: object, point_at: surface.top, axis: -z}
        lock: [rx, ry]
        tolerance: 3deg
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
