# why: every input-mapping form: linear by 'axes' (with a negated DoF), linear by 'matrix',
# tilt 'toward' a frame and tilt along a fixed 'direction'; frame local and base; static and
# dynamic feature frames; dead zones and gains with units and $parameters. Replaces the bundled
# 'pour' (instantiated for lab_bottle; the target may be any container).
template: pour
doc: Pour from a held bottle into a container.
applies_to: _bottle
arguments: {target: _container, hand: _hand}
inputs: 3
parameters:
  pour_distance: 10cm
  tilt_gain: 20deg/s
  slow: 2cm/s
target: target.opening
pddl:
  precondition: [grasped object hand, filled object, not filled target]
  effect: [filled target]
start: approach
end: done
states:
  approach:
    input_mappings:
      # the matrix form of axes {x: tx, y: ty, z: tz}
      - type: linear
        frame: base
        feature: object.tip
        matrix:
          - [1, 0, 0]
          - [0, 1, 0]
          - [0, 0, 1]
          - [0, 0, 0]
          - [0, 0, 0]
          - [0, 0, 0]
        gain: {translation: 6cm/s}
    active_constraints:
      - {type: cone, frame: target.opening, axis: z, half_angle: 30deg, feature: object.tip}
    transitions:
      - to: tilt
        when: {distance: {from: object.tip, to: target.opening, below: $pour_distance}}
  tilt:
    input_mappings:
      - type: tilt
        frame: local
        feature: {frame: object.tip, point_at: target.opening, axis: x}
        inputs: [x, y]
        axis: y
        toward: target.opening
        dead_zone: 0.1
        gain: {rotation: $tilt_gain}
      - {type: linear, frame: base, feature: object.tip, axes: {z: tz}, gain: {translation: $slow}}
    transitions:
      - {to: fixed_tilt, when: {trigger: true}}
  fixed_tilt:
    doc: The same tilt along a fixed input direction, and turning about the bottle axis.
    input_mappings:
      - type: tilt
        frame: local
        feature: object.tip
        inputs: [x, y]
        axis: -y
        direction: [0.6, 0.8]
        gain: {rotation: 0.2rad/s}
      - {type: linear, frame: local, feature: object.tip, axes: {z: -rz}, dead_zone: 0.05,
         gain: {rotation: 30deg/s}}
    effects: [filled target]
    transitions:
      - {to: done, when: {distance: {from: object.tip, to: target.opening, above: 15cm}}}
  done: {}
