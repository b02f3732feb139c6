# yaml-language-server: $schema=../schemas/template.schema.json
# SCT drink_from_mug: bring a held mug to the user's mouth and tilt it to drink.
template: drink_from_mug
doc: >-
  The user brings the held mug, upright, to the mouth inside a cone in front of the face;
  close to the mouth the arm turns compliant and two input DoFs tilt the mug about its rim
  towards the mouth. The trigger ends the sip: the mug is set upright and the task ends once
  it is away from the face. The virtual workspace (§2.3.3) keeps the arm out of the face.
applies_to: _mug
arguments: {hand: _hand}
parameters:
  # rim-to-mouth distance from which tilting is offered, and within which the sip keeps the rim:
  # at 8cm (the edge of the mouth region) the compliant sip let the held mug sag 1-1.6cm out of it
  sip_distance: 5cm
  leave_distance: 20cm
  tilt_gain: 10deg/s
target: mouth
pddl:
  precondition: [grasped object hand, filled object]
  effect: [drunk object]
success:
  - near: {from: object.opening, to: mouth, within: 8cm, for: 0.5s}   # at the mouth, 0.5 s in all
park_after: true   # drinking leaves the wrist turned half round: go home after it
start: bring
end: done
states:
  bring:
    doc: Translate the rim, upright, inside a 35deg cone in front of the mouth.
    robot:
      stiffness: {translation: 600N/m, rotation: 60Nm/rad}
      damping: 0.8
      elbow: outward
      hand: hold
      gates: [mouth]   # the rim to the lips; the rest of the body stays closed
    input_mappings:
      - type: linear
        frame: base
        feature: object.opening
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: cone, frame: mouth, axis: x, half_angle: 35deg, feature: object.opening}
      # upright, and held from its far side, the hand in front of it (robot/edan.yaml)
      - {type: orientation, frame: mouth_facing, feature: object, lock: [rx, ry, rz], tolerance: 3deg}
    transitions:
      - {to: sip, when: {distance: {from: object.opening, to: mouth, below: $sip_distance}}}
  sip:
    doc: Compliant at the face; tilt the mug about its rim towards the mouth.
    robot:
      stiffness: {translation: 300N/m, rotation: 20Nm/rad}
      damping: 0.9
      elbow: outward
      hand: hold
      gates: [mouth]   # the rim to the lips; the rest of the body stays closed
    input_mappings:
      - type: tilt
        frame: local
        feature: {frame: object.opening, point_at: mouth, axis: x}
        inputs: [x, y]
        axis: y
        toward: mouth
        dead_zone: 0.1
        gain: {rotation: $tilt_gain}
    active_constraints:
      - {type: sphere, frame: mouth, feature: object.opening, radius: $sip_distance, inside: true}
    user:   # tip the top of the vessel 40deg towards the lips, hold, confirm
      goal: {measure: {lean: {of: object, toward: mouth, from: object.opening}}, to: 40deg, hold: 1.5s}
    transitions:
      - {to: lower, when: {trigger: true}}
  lower:
    doc: The mug is set upright and taken away from the face.
    robot:
      stiffness: {translation: 600N/m, rotation: 60Nm/rad}
      damping: 0.8
      elbow: outward
      hand: hold
      gates: [mouth]   # the rim to the lips; the rest of the body stays closed
    effects: [drunk object]
    input_mappings:
      - type: linear
        frame: base
        feature: object.opening
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    transitions:
      - {to: done, when: {distance: {from: object.opening, to: mouth, above: $leave_distance}}}
  done: {}
