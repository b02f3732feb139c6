# expect: E-value 61:53
# why: a negative whole-body r_x (the radius of the boundary in W): the platform would never rest.
template: open_fridge
doc: >-
  The user brings the open hand to the handle inside a cone until the palm's time-of-flight
  sensor sees the bar; the hand closes and the user pulls the door open on an arc about the
  hinge. At 70deg the hand lets go and backs away.
applies_to: _fridge
arguments: {hand: _hand}
parameters:
  open_angle: 70deg      # wide enough to reach in with the arm
  retreat_distance: 10cm
target: object.handle
pddl:
  precondition: [free hand, not open object]
  effect: [open object]
success:
  - joint: {of: object, above: 60deg}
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
    transitions:
      - {to: swing, when: {hand: grasped}}
      - {to: approach, when: {hand: empty}}
  swing:
    doc: >-
      Stiff enough to break the door seal; any horizontal input is projected on the arc of the
      handle about the hinge, the hand turning with the door.
    robot:
      stiffness: {translation: 1500N/m, rotation: 120Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
      # the door swings towards the chair: it backs away once the hand comes within 45 cm of
      # the arm's base (§2.3.2), and while the elbow folds to within 20deg of its limit. That
      # comes first: at 0.6 m the elbow was at its limit, the door stalled at 15deg, the arm
      # pulling on the handle turned the chair, and the door was let shut (1 seed in 20)
      whole_body: {enabled: true, x_min: 0.45, r_x: -0.8, elbow_margin: 20deg}
    input_mappings:
      # the tangent of the circle (§2.6.1): x turns the hand about the hinge, with the door
      - {type: linear, frame: local, feature: object.hinge, axes: {x: rz}, gain: {rotation: 0.3rad/s}}
    active_constraints:
      - type: arc
        frame: object.hinge
        axis: z
        radius: object.handle_radius
        range: [0, 100deg]
    transitions:
      - {to: release_handle, when: {joint: {of: object, above: $open_angle}}}
  release_handle:
    robot:
      # soft, and the chair at rest: the swing's command leads the hand held by the door (by
      # 0.4 m, measured); letting go at 800 N/m with the whole body on, the hand sprang to it,
      # the chair turned under it and the door swung back from 72 to 59 degrees. Its
      # orientation leads too: at 50 Nm/rad the opening hand, still on the handle, turned to
      # it and levered the door back from 72 to 60 degrees (kitchen seed 16)
      stiffness: {translation: 200N/m, rotation: 5Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
      whole_body: {enabled: false}
    effects: [open object]
    transitions:
      - {to: retreat, when: {hand: open}}
  retreat:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.handle, above: $retreat_distance}}}
  done: {}
