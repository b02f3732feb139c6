# why: every event type in transitions: distance (position, angle, along an axis), force (with
# and without an axis), sensor (a length and a force sensor), hand, trigger, joint (a prismatic
# joint, so a length), timer, and the combinations all/any, nested. Replaces the bundled 'open_drawer'.
template: open_drawer
doc: Open a drawer, with one transition per kind of event.
applies_to: _drawer
arguments: {hand: _hand}
parameters:
  contact_force: 5N
  open_distance: 15cm
  aligned: 5deg
target: object.handle
pddl:
  precondition: [free hand, not open object]
  effect: [open object]
start: approach
end: done
states:
  approach:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
      interpolator: {max_velocity: 10cm/s, max_angular_velocity: 30deg/s}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: cone, frame: object.handle, axis: -x, half_angle: 20deg, orient: true}
    transitions:
      - to: grasp_handle
        when:
          all:
            - {distance: {from: ee, to: object.handle, below: 2cm}}
            - {distance: {from: ee, to: object.handle, measure: angle, below: $aligned}}
            - any:
                - {force: {above: $contact_force}}
                - {force: {axis: x, above: 3N}}
                - {sensor: {name: tof, below: 2.5cm}}
                - {sensor: {name: ee_force, above: 4N}}
  grasp_handle:
    robot:
      hand: {command: close, grasp: object.handle}
    transitions:
      - {to: pull, when: {hand: grasped}}
      - {to: approach, when: {hand: empty}}
      - {to: approach, when: {timer: 3s}}
  pull:
    robot: {hand: hold}
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [0, object.travel]}
    transitions:
      - {to: release_handle, when: {joint: {of: object, above: $open_distance}}}
      - {to: release_handle, when: {trigger: true}}
  release_handle:
    robot: {hand: open}
    effects: [open object]
    transitions:
      - {to: retreat, when: {hand: open}}
      - {to: retreat, when: {timer: 1500ms}}
  retreat:
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.handle, above: 10cm}}}
      - {to: done, when: {distance: {from: ee, to: object.handle, axis: -z, above: 6cm}}}
      - {to: done, when: {hand: closed}}
  done: {}
