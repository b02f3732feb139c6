# yaml-language-server: $schema=../../../schemas/template.schema.json
# SCT press_switch: press a wall switch's push button with the flat of the open hand.
template: press_switch
doc: >-
  The user brings the open hand, palm first, to the button inside a cone, then pushes straight
  in along the button's axis (thumb and fingers pass beside the plate) until the button is in
  (its joint travel) or the hand meets its stop (the force); the hand holds it in a moment and
  backs straight out. No grasp: the palm pushes, and nothing but the palm touches the switch.
applies_to: _switch
arguments: {hand: _hand}
parameters:
  align_distance: 4cm    # cone -> the button's axis: the fingertips reach the cap's face
  leave_align: 8cm       # back out to the cone (hysteresis above align_distance)
  touch_distance: 1cm    # the palm at the cap: push slowly from here
  contact_force: 2N      # or the palm touches it
  pressed_travel: 6mm    # the button counts as pressed (of its 1 cm travel)
  stop_force: 6N         # or the hand pushes against the button's stop
  hold_time: 0.6s        # held in (the success asks for 0.3 s)
  retreat_distance: 12cm # the fingertips clear of the cap again
target: object.handle
dock: object.dock
pddl:
  precondition: [free hand, not switched_on object]
  effect: [switched_on object]
success:
  - joint: {of: object, above: $pressed_travel, for: 0.3s}   # pressed past its travel, 0.3 s in all
  - no_contact: {with: object, allow: [{robot: hand, on: moving}]}   # the hand on the button only
start: approach
end: done
states:
  approach:
    doc: Free translation; the cone turns the palm to face the button.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      # apex at the lined-up pose, opening out of the wall (-x of the EE pose there)
      - {type: cone, frame: object.handle, axis: -x, half_angle: 25deg, orient: true}
    transitions:
      - {to: align, when: {distance: {from: ee, to: object.handle, below: $align_distance}}}
  align:
    doc: >-
      On the button's axis, the palm square to it and turned so that thumb and fingers pass
      beside the plate; only in and out.
    robot:
      stiffness: {translation: 800N/m, rotation: 60Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 4cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [-1.5cm, 25cm]}
      - {type: orientation, frame: object.press, lock: [rx, ry, rz], tolerance: 2deg}
    transitions:
      - to: push
        when:
          any:
            - {distance: {from: ee, to: object.press, below: $touch_distance}}
            - {force: {above: $contact_force}}
      - {to: approach, when: {distance: {from: ee, to: object.handle, above: $leave_align}}}
  push:
    doc: Slowly in along the button's axis until it is in (or on its stop).
    robot:
      stiffness: {translation: 800N/m, rotation: 60Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    max_lead: 1.5cm     # pushing on the stop adds at most 12 N
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 3cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [-1.5cm, 25cm]}
      - {type: orientation, frame: object.press, lock: [rx, ry, rz], tolerance: 2deg}
    transitions:
      - to: hold
        when:
          any:
            - {joint: {of: object, above: $pressed_travel}}
            - {force: {above: $stop_force}}
      - {to: align, when: {distance: {from: ee, to: object.slide, axis: x, above: 3cm}}}
  hold:
    doc: No input; the hand stays where it pressed, holding the button in.
    robot:
      stiffness: {translation: 800N/m, rotation: 60Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    max_lead: 1.5cm
    effects: [switched_on object]
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [-1.5cm, 25cm]}
      - {type: orientation, frame: object.press, lock: [rx, ry, rz], tolerance: 2deg}
    transitions:
      - {to: retreat, when: {timer: $hold_time}}
  retreat:
    doc: Straight back out along the button's axis; the button springs back.
    robot:
      stiffness: {translation: 800N/m, rotation: 60Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [-1.5cm, 30cm]}
      - {type: orientation, frame: object.press, lock: [rx, ry, rz], tolerance: 2deg}
    transitions:
      # along the button's axis (out of the wall), not the plain distance: the pressed hand
      # is past the cap's rest face, and going further in would also raise the distance
      - {to: done, when: {distance: {from: ee, to: object.slide, axis: x, above: $retreat_distance}}}
  done: {}
