# why: every success check and every measure of the simulated person's goals and aims, valid (a pour that also watches a door, a surface and the mouth).
template: pour
applies_to: _bottle
arguments: {target: _container, surface: _surface, door: _door, hand: _hand}
parameters: {rise: 3cm, poured_for: 1s, past: 30cm}
park_after: true
pddl:
  precondition: [grasped object hand, filled object, not filled target]
  effect: [filled target]
success:
  - held: object
  - lifted: {object: object, by: $rise}
  - at_rest: {object: target, on: surface.top, within: 1cm, upright: 10deg, speed: 5cm/s}
  - joint: {of: door, above: 60deg}
  - joint: {of: door, below: 120deg, for: 0.5s}
  - near: {from: object.tip, to: mouth, within: 8cm, for: 500ms}
  - stream: {from: object.tip, into: target.opening, for: $poured_for}
  - stream: {from: object.tip, into: target.opening, within: 3cm, tilt: 80deg, for: 1s}
  - passed: {frame: base, plane: door, past: $past, width: 0.9}
  - no_contact: {with: door, robot: arm, allow: [{robot: hand, on: moving}, {robot: hand, on: fixed, until: let_go}]}
start: aim
end: done
states:
  aim:
    user:
      aim:
        - {ring: {of: object.tip, around: target.opening, radius: 12cm, above: 20cm}}
        - {distance: {from: object.tip, to: target.opening}, weight: 0.5}
        - {spot: object, weight: 5}
        - {height: object}
    transitions:
      - {to: tilt, when: {distance: {from: object.tip, to: target.opening, below: 25cm}}}
  tilt:
    user:
      goal:
        measure: {lean: {of: object, toward: target.opening, from: object.tip}}
        to: 95deg
        hold: 2s
        steer:
          - {lean: {of: object, toward: mouth}, weight: -1}
          - {stream_miss: {from: object.tip, into: target.opening}, weight: 20}
    transitions:
      - {to: lift, when: {trigger: true}}
  lift:
    effects: [filled target]
    user:
      goal: {measure: {height: ee}, by: 8cm}
    transitions:
      - {to: done, when: {any: [{trigger: true}, {timer: 5s}]}}
  done: {}
