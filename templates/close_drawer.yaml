# yaml-language-server: $schema=../schemas/template.schema.json
# SCT close_drawer: push an open drawer shut with the flat hand.
template: close_drawer
doc: >-
  The user brings the open hand to the handle of the open drawer inside a cone, turned a
  quarter turn from the grasp (thumb above the bar, fingers below it), until the fingertips
  touch the front (a force event, §2.6.3), then pushes the drawer in on a line along its slide;
  once it is shut the hand backs away. No grasp: the open hand pushes.
applies_to: _drawer
arguments: {hand: _hand}
parameters:
  contact_force: 5N
  closed_below: 1cm      # the drawer counts as shut
  retreat_distance: 10cm
target: object.handle
pddl:
  precondition: [free hand, open object]
  effect: [not open object]
success:
  - joint: {of: object, below: 1cm}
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
      # as in push: the open drawer's handle may lie at the arm's full stretch, and a drawer
      # the fingertips touch before the force event slides in ahead of the hand (kitchen seed
      # 19: from 18 to 8 cm, out of reach, the chair standing 1.2 m from it); the chair does
      # not give way to the hand's own push (yields: false)
      whole_body: {enabled: true, r_x: 0.85, y_min: -0.90, y_max: 0.90, yields: false}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: cone, frame: object.handle, axis: -x, half_angle: 20deg, orient: true}
      # thumb above the bar, fingers below it: nothing of the open hand behind the bar's ends
      - {type: orientation, frame: object.push, lock: [rx], tolerance: 5deg}
    transitions:
      - to: push
        when:
          all:
            - {distance: {from: ee, to: object.handle, below: 3cm}}
            - {force: {above: $contact_force}}
  push:
    doc: Input x pushes along EE x, into the drawer, on the line of the slide.
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
      # the fingertips on the front, the closed drawer lies at the arm's full stretch from a
      # dock for opening it: the chair follows the hand forward beyond 85 cm (§2.3.2), and
      # does not turn, nor back away from the drawer it pushes
      whole_body: {enabled: true, r_x: 0.85, y_min: -0.90, y_max: 0.90, yields: false}
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [0, object.travel]}
    transitions:
      - {to: retreat, when: {joint: {of: object, below: $closed_below}}}
  retreat:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
      whole_body: {enabled: false}
    effects: [not open object]
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.handle, above: $retreat_distance}}}
  done: {}
