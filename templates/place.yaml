# yaml-language-server: $schema=../schemas/template.schema.json
# SCT place: put a held object down on a surface and let go of it.
template: place
doc: >-
  The user carries the held object upright to the chosen spot and lowers it; when the
  surface pushes back the hand opens, and the user backs the hand away along the grasp axis.
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
parameters:
  contact_force: 4N       # upward reaction of the surface on the held object
  retreat_distance: 8cm   # clear of the object: the task ends
target: surface.top
pddl:
  precondition: [grasped object hand]
  effect: [on object surface, free hand, not grasped object hand]
success:
  - at_rest: {object: object, on: surface.top}   # out of the hand, upright, still, on the top
start: carry
end: done
states:
  carry:
    doc: Free translation, object upright; touching down ends the carry.
    robot:
      stiffness: {translation: 800N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: hold
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    user:   # over the spot it was picked from, then down: sideways first while far
      aim: [{spot: object, weight: 5}, {height: object}]
    transitions:
      # force along EE z, which is up in the side grasp (robot/edan.yaml)
      - {to: open_hand, when: {force: {axis: z, above: $contact_force}}}
  open_hand:
    doc: Compliant, so the object settles flat while the fingers open.
    robot:
      stiffness: {translation: 300N/m, rotation: 20Nm/rad}
      damping: 0.8
      elbow: outward
      hand: open
    effects: [on object surface, free hand, not grasped object hand]
    transitions:
      - {to: retreat, when: {hand: open}}
  retreat:
    doc: Back out along the grasp axis, now fixed since the object stands still.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: line, frame: object.grasp_side, axis: x, range: [-20cm, 0]}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.grasp_side, above: $retreat_distance}}}
  done: {}
