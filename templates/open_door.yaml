# yaml-language-server: $schema=../schemas/template.schema.json
# SCT open_door: push a door open about its hinge and drive the wheelchair through (§2.3.1-2).
template: open_door
doc: >-
  The user grasps the door handle, then pushes the door open on an arc about the hinge while
  whole-body control moves the wheelchair after the hand (§2.3.2). From 60deg on the elbow
  tucks in (compact, §2.3.1) and the wheelchair follows the hand closely through the doorway,
  the hand holding the door open; the trigger says the user is through, and the hand lets go.
applies_to: _door
arguments: {hand: _hand}
parameters:
  pass_angle: 60deg      # open enough for the 0.70 m wide wheelchair
target: object.handle
pddl:
  precondition: [free hand, not open object]
  effect: [open object, passed object]
start: approach
end: done
states:
  approach:
    doc: Free translation inside a cone on the handle, hand turned to face it.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
      whole_body: {enabled: false}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: cone, frame: object.handle, axis: -x, half_angle: 20deg, orient: true}
    transitions:
      - to: grasp_handle
        when:
          any:
            - {sensor: {name: tof, below: 2.5cm}}
            - {distance: {from: ee, to: object.handle, below: 5mm}}
  grasp_handle:
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: {command: close, grasp: object.handle}
      whole_body: {enabled: false}
    transitions:
      - {to: push_open, when: {hand: grasped}}
      - {to: approach, when: {hand: empty}}
  push_open:
    doc: >-
      Horizontal input is projected on the handle's arc; the wheelchair drives after the hand
      when it leaves the boundaries x_min, r_x, y_min, y_max around the arm base (§2.3.2).
    robot:
      stiffness: {translation: 1200N/m, rotation: 100Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
      whole_body: {enabled: true, x_min: 0.30, r_x: 0.80, y_min: -0.30, y_max: 0.30}
    input_mappings:
      # the tangent of the circle (§2.6.1): x turns the hand about the hinge, with the door
      - {type: linear, frame: local, feature: object.hinge, axes: {x: rz}, gain: {rotation: 0.3rad/s}}
    active_constraints:
      - {type: arc, frame: object.hinge, axis: z, radius: object.handle_radius, range: [0, 110deg]}
    transitions:
      - {to: pass, when: {joint: {of: object, above: $pass_angle}}}
  pass:
    doc: >-
      Elbow compact to narrow the system; tight boundaries so the wheelchair follows the hand,
      which keeps the door open on the rest of its arc.
    robot:
      stiffness: {translation: 1200N/m, rotation: 100Nm/rad}
      damping: 0.7
      elbow: compact
      hand: hold
      whole_body: {enabled: true, x_min: 0.25, r_x: 0.60, y_min: -0.20, y_max: 0.20}
    effects: [open object]
    input_mappings:
      # the tangent of the circle (§2.6.1): x turns the hand about the hinge, with the door
      - {type: linear, frame: local, feature: object.hinge, axes: {x: rz}, gain: {rotation: 0.3rad/s}}
    active_constraints:
      - type: arc
        frame: object.hinge
        axis: z
        radius: object.handle_radius
        range: [$pass_angle, 110deg]
    transitions:
      - {to: release_handle, when: {trigger: true}}
  release_handle:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: compact
      hand: open
      whole_body: {enabled: false}
    effects: [passed object]
    transitions:
      - {to: done, when: {hand: open}}
  done: {}
