# yaml-language-server: $schema=../schemas/template.schema.json
# SCT pour: pour from a held bottle into a container (§2.6.1, Fig. 9).
template: pour
doc: >-
  The user brings the bottle's tip above the target's opening inside a cone, the bottle kept
  upright. Then two input DoFs tilt the bottle about its tip: their scalar product with the
  horizontal direction to the opening (pushing towards the container pours, pulling back
  rights it), while the third raises and lowers the tip. The trigger ends pouring; the bottle
  is set upright and the task ends once the user has moved it away.
applies_to: _bottle
arguments: {target: _container, hand: _hand}
inputs: 3
parameters:
  pour_distance: 25cm    # tip-to-opening distance from which tilting is offered: an upright
                         # 25 cm bottle beside a 10 cm mug has its tip ~20 cm above the rim
  leave_distance: 30cm   # beyond pour_distance: moved away
  tilt_gain: 20deg/s
target: target.opening
pddl:
  precondition: [grasped object hand, filled object, not filled target]
  effect: [filled target]
success:
  - stream: {from: object.tip, into: target.opening, for: 1s}   # landing inside the rim, 1 s in all
start: approach
end: done
states:
  approach:
    doc: Translate the tip, upright, inside a 35deg cone standing on the opening.
    robot:
      stiffness: {translation: 800N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    input_mappings:
      - type: linear
        frame: base
        feature: object.tip
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: cone, frame: target.opening, axis: z, half_angle: 35deg, feature: object.tip}
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    user:   # the upright tip beside and above the rim, so the bottle clears it when tilting
      aim: [{ring: {of: object.tip, around: target.opening, radius: 12cm, above: 20cm}}]
    transitions:
      - to: tilt
        when: {distance: {from: object.tip, to: target.opening, below: $pour_distance}}
  tilt:
    doc: Tilt about the tip, whose x axis always points at the opening (dynamic feature frame).
    robot:
      stiffness: {translation: 1000N/m, rotation: 100Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    input_mappings:
      # turning about y brings the bottle axis (tip z) towards x, i.e. towards the opening
      - type: tilt
        frame: local
        feature: {frame: object.tip, point_at: target.opening, axis: x}
        inputs: [x, y]
        axis: y
        toward: target.opening
        dead_zone: 0.1
        gain: {rotation: $tilt_gain}
      - {type: linear, frame: base, feature: object.tip, axes: {z: tz}, gain: {translation: 2cm/s}}
    active_constraints:
      # 25 cm: the upright bottle's body must clear the rim beside the opening when tilting starts
      - {type: sphere, frame: target.opening, feature: object.tip, radius: 25cm, inside: true}
    user:
      # lean the bottle 95deg towards the opening and pour for 2 s, the stream kept on the
      # opening by the tip's height: 1 cm of miss weighs as much as 11deg of lean
      goal:
        measure: {lean: {of: object, toward: target.opening}}
        to: 95deg
        hold: 2s
        steer:
          - {lean: {of: object, toward: target.opening}, weight: -1}
          - {stream_miss: {from: object.tip, into: target.opening}, weight: 20}
    transitions:
      - {to: upright, when: {trigger: true}}
  upright:
    doc: The bottle is set upright again and can be moved away freely.
    robot:
      stiffness: {translation: 800N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    effects: [filled target]
    input_mappings:
      - type: linear
        frame: base
        feature: object.tip
        axes: {x: tx, y: ty, z: tz}
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    transitions:
      - to: done
        when: {distance: {from: object.tip, to: target.opening, above: $leave_distance}}
  done: {}
