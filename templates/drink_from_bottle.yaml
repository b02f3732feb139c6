# yaml-language-server: $schema=../schemas/template.schema.json
# SCT drink_from_bottle: bring a held bottle to the user's mouth and tilt it to drink.
template: drink_from_bottle
doc: >-
  As drink_from_mug, about the bottle's tip: the user brings the tip, upright, to the mouth
  inside a cone in front of the face, tilts the bottle about its tip (more than a mug needs,
  hence the faster tilt), and ends the sip with the trigger.
applies_to: _bottle
arguments: {hand: _hand}
parameters:
  # as drink_from_mug: at 8cm (the edge of the mouth region) the compliant sip let the held
  # bottle sag out of it (it reached the mouth only while the grasp crept round, see
  # sctkit/sim/scene.py GRASP_SOLREF)
  sip_distance: 5cm
  leave_distance: 20cm
  tilt_gain: 15deg/s
target: mouth
pddl:
  precondition: [grasped object hand, filled object]
  effect: [drunk object]
success:
  - near: {from: object.tip, to: mouth, within: 8cm, for: 0.5s}   # at the mouth, 0.5 s in all
park_after: true   # drinking leaves the wrist turned half round: go home after it
start: bring
end: done
states:
  bring:
    doc: Translate the tip, upright, inside a 35deg cone in front of the mouth.
    robot:
      stiffness: {translation: 600N/m, rotation: 60Nm/rad}
      damping: 0.8
      elbow: outward
      hand: hold
    input_mappings:
      - type: linear
        frame: base
        feature: object.tip
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: cone, frame: mouth, axis: x, half_angle: 35deg, feature: object.tip}
      # upright, and held from its far side, the hand in front of it (robot/edan.yaml)
      - {type: orientation, frame: mouth_facing, feature: object, lock: [rx, ry, rz], tolerance: 3deg}
    transitions:
      - {to: sip, when: {distance: {from: object.tip, to: mouth, below: $sip_distance}}}
  sip:
    doc: Compliant at the face; tilt the bottle about its tip towards the mouth.
    robot:
      stiffness: {translation: 300N/m, rotation: 20Nm/rad}
      damping: 0.9
      elbow: outward
      hand: hold
    input_mappings:
      - type: tilt
        frame: local
        feature: {frame: object.tip, point_at: mouth, axis: x}
        inputs: [x, y]
        axis: y
        toward: mouth
        dead_zone: 0.1
        gain: {rotation: $tilt_gain}
    active_constraints:
      - {type: sphere, frame: mouth, feature: object.tip, radius: $sip_distance, inside: true}
    user:   # tip the top of the vessel 40deg towards the lips, hold, confirm
      goal: {measure: {lean: {of: object, toward: mouth, from: object.tip}}, to: 40deg, hold: 1.5s}
    transitions:
      - {to: lower, when: {trigger: true}}
  lower:
    doc: The bottle is set upright and taken away from the face.
    robot:
      stiffness: {translation: 600N/m, rotation: 60Nm/rad}
      damping: 0.8
      elbow: outward
      hand: hold
    effects: [drunk object]
    input_mappings:
      - type: linear
        frame: base
        feature: object.tip
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    transitions:
      - {to: done, when: {distance: {from: object.tip, to: mouth, above: $leave_distance}}}
  done: {}
