# yaml-language-server: $schema=../schemas/template.schema.json
# SCT open_drawer: grasp a drawer's handle and pull it out along its slide (Fig. 9).
template: open_drawer
doc: >-
  The user brings the open hand to the handle inside a cone until it touches (a force event,
  §2.6.3); the hand closes on the handle and the user pulls the drawer out on a line along its
  slide. Once it is 15 cm open the hand lets go and backs away.
applies_to: _drawer
arguments: {hand: _hand}
parameters:
  contact_force: 5N      # fingers touching the handle or the drawer front
  open_distance: 17cm    # opened enough to reach into (the criterion: 15 cm): it settles back ~1 cm
  retreat_distance: 10cm
target: object.handle
autostart: {distance: 0.25, residual: 0.05}
pddl:
  precondition: [free hand, not open object]
  effect: [open object]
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
          all:
            - {distance: {from: ee, to: object.handle, below: 2cm}}
            - {force: {above: $contact_force}}
  grasp_handle:
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: {command: close, grasp: object.handle}
    transitions:
      - {to: pull, when: {hand: grasped}}
      - {to: approach, when: {hand: empty}}   # missed the bar
  pull:
    doc: >-
      Input x moves the hand along EE x (into the drawer), so pulling the input back pulls the
      drawer; the line through the slide keeps the motion on the runners.
    robot:
      stiffness: {translation: 1200N/m, rotation: 100Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: line, frame: object.slide, axis: x, range: [0, object.travel]}
      - {type: orientation, frame: object.slide, lock: [rx, ry], tolerance: 3deg}
    transitions:
      - {to: release_handle, when: {joint: {of: object, above: $open_distance}}}
  release_handle:
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    effects: [open object]
    transitions:
      - {to: retreat, when: {hand: open}}
  retreat:
    doc: Back away from the handle along the approach axis.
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
