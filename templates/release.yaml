# yaml-language-server: $schema=../schemas/template.schema.json
# SCT release: let go of a held container that stands on a surface (§2.4.1, §2.2).
template: release
doc: >-
  For a container already resting on (or just above) a surface, e.g. after the user set it
  down in direct control: the arm turns compliant and the user lowers it until it sits, or
  confirms with the trigger; the hand opens and backs away. Inherited by every container
  and instantiated with its grasp frame (the spec's polymorphism example, §2.4.1).
applies_to: _container
arguments: {surface: _surface, hand: _hand}
parameters:
  contact_force: 3N
  retreat_distance: 8cm
target: surface.top
# Never automatic: the EE is at the held object whenever release is possible, so any distance
# threshold would start it right after every pick. The user starts it from the task list.
autostart: false
pddl:
  precondition: [grasped object hand]
  effect: [on object surface, free hand, not grasped object hand]
success:
  - at_rest: {object: object, on: surface.top}   # out of the hand, upright, still, on the top
start: settle
end: done
states:
  settle:
    doc: Only down, compliant and upright, until the container sits on the surface.
    robot:
      stiffness: {translation: 400N/m, rotation: 30Nm/rad}
      damping: 0.8
      elbow: outward
      hand: hold
    input_mappings:
      - {type: linear, frame: base, axes: {z: tz}, gain: {translation: 2cm/s}}
    active_constraints:
      - {type: orientation, frame: base, feature: object, lock: [rx, ry], tolerance: 3deg}
    user:   # over the spot it was picked from, then down: sideways first while far
      aim: [{spot: object, weight: 5}, {height: object}]
    transitions:
      - to: open_hand
        when: {any: [{force: {axis: z, above: $contact_force}}, {trigger: true}]}
  open_hand:
    robot:
      stiffness: {translation: 300N/m, rotation: 20Nm/rad}
      damping: 0.8
      elbow: outward
      hand: open
    effects: [on object surface, free hand, not grasped object hand]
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
    active_constraints:
      - {type: line, frame: object.grasp_side, axis: x, range: [-20cm, 0]}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.grasp_side, above: $retreat_distance}}}
  done: {}
