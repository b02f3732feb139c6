# yaml-language-server: $schema=../schemas/template.schema.json
# SCT pick: grasp an object standing on a surface from the side (§2.6, Fig. 9).
template: pick
doc: >-
  The user steers the open hand inside a cone towards the side grasp (choosing the approach
  angle), then pushes straight in until the palm's time-of-flight sensor sees the object; the
  hand closes, and the user lifts the object clear and confirms with the trigger.
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
inputs: 3
parameters:
  align_distance: 5cm   # cone -> straight final approach
  leave_align: 8cm      # back out to the cone (hysteresis above align_distance)
  tof_close: 2.5cm      # palm-to-object gap that closes the hand (grasp frames leave 2 cm)
  lift_gain: 4cm/s
target: object.grasp_side
autostart: {distance: 0.20, residual: 0.05}
pddl:
  precondition: [free hand, on object surface]
  effect: [grasped object hand, not free hand, not on object surface]
success:
  - held: object                      # in the hand at the end ...
  - lifted: {object: object, by: 3cm}  # ... and clear of where it stood
start: approach
end: done
states:
  approach:
    doc: Free translation; the cone turns the hand to face the grasp.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      # apex at the grasp, opening back along the approach (-x of the grasp frame)
      - {type: cone, frame: object.grasp_side, axis: -x, half_angle: 25deg, orient: true}
    transitions:
      - {to: align, when: {distance: {from: ee, to: object.grasp_side, below: $align_distance}}}
  align:
    doc: Only forward and back along the grasp axis, slowly, hand aligned with the grasp.
    robot:
      stiffness: {translation: 800N/m, rotation: 60Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 3cm/s}}
    active_constraints:
      - {type: line, frame: object.grasp_side, axis: x, range: [-12cm, 0]}
      - {type: orientation, frame: object.grasp_side, lock: [rx, ry, rz], tolerance: 2deg}
    transitions:
      - to: close_hand
        when:
          any:
            - {sensor: {name: tof, below: $tof_close}}
            - {distance: {from: ee, to: object.grasp_side, below: 5mm}}
      - {to: approach, when: {distance: {from: ee, to: object.grasp_side, above: $leave_align}}}
  close_hand:
    doc: The EE target is held (no input) while the fingers close to the side grasp.
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: {command: close, grasp: object.side}
    transitions:
      - {to: lift, when: {hand: grasped}}
      - {to: align, when: {hand: empty}}   # closed on nothing: open again and retry
  lift:
    doc: Straight up only, the object kept upright; the trigger ends the task.
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    effects: [grasped object hand, not free hand, not on object surface]
    input_mappings:
      - {type: linear, frame: base, axes: {z: tz}, gain: {translation: $lift_gain}}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    user:   # the simulated person raises the hand 8 cm, holds still, confirms
      goal: {measure: {height: ee}, by: 8cm, hold: 0.5s}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
