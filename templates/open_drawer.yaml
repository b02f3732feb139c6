# yaml-language-server: $schema=../schemas/template.schema.json
# SCT open_drawer: grasp a drawer's handle and pull it out along its slide (Fig. 9).
template: open_drawer
doc: >-
  The user brings the open hand to the handle inside a cone until it touches (a force event,
  §2.6.3), beside the bar's centre on the thumb's side (the class's grasp_bar); the hand closes
  on the handle and the user pulls the drawer out on a line along its slide. Once it is 20 cm
  open the hand lets go, slides off the bar's end and backs away.
applies_to: _drawer
arguments: {hand: _hand}
parameters:
  contact_force: 5N      # fingers touching the handle or the drawer front
  # the criterion is 15 cm: the opening fingers lever the bar back in (by 6.5 cm, measured,
  # at 800 N/m in release_handle; 0.5-2 cm now)
  open_distance: 20cm
  clear_distance: 5cm    # the EE this far along the bar: the open thumb clear of its end
  retreat_distance: 15cm  # the fingertips in front of the bar
target: object.grasp_bar
autostart: {distance: 0.25, residual: 0.05}
pddl:
  precondition: [free hand, not open object]
  effect: [open object]
success:
  - joint: {of: object, above: 15cm}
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
      # a chair left 1.1-1.2 m from the handle by the task before (inside the dock's
      # tolerance) leaves the open hand stalled 8-10 cm short of the bar at the arm's full
      # stretch: the chair follows the hand forward beyond 85 cm (§2.3.2), not back off its touch
      whole_body: {enabled: true, r_x: 0.85, y_min: -0.90, y_max: 0.90, yields: false}
    # the grasp starts with the hand, not just the command, at the bar: a hand caught 8 cm
    # out with a finger on the bar's face (2.5 cm high, inside the cone) had the command at
    # the apex; the closing hand missed, and the approach fired again at once (measured)
    max_lead: 3cm
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      # beside the bar's centre by all of grasp_bar's 3 cm: the cone alone let the hand land
      # 1 cm nearer the centre, and the thumb closed inside the standoff (trapped, measured)
      - {type: plane, frame: object.grasp_bar, normal: y}
      - {type: cone, frame: object.grasp_bar, axis: -x, half_angle: 20deg, orient: true}
      # level with the bar (thumb in its plane, the fingers above and below): rolled by 20°,
      # a finger lands on the bar and the closing hand misses it, again and again (measured)
      - {type: orientation, frame: object.handle, lock: [rx], tolerance: 5deg}
    transitions:
      - to: grasp_handle
        when:
          all:
            - {distance: {from: ee, to: object.grasp_bar, below: 2cm}}
            - {force: {above: $contact_force}}
  grasp_handle:
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      whole_body: {enabled: false}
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
      - {type: line, frame: object.pull, axis: x, range: [0, object.travel]}
      - {type: orientation, frame: object.slide, lock: [rx, ry], tolerance: 3deg}
    transitions:
      - {to: release_handle, when: {joint: {of: object, above: $open_distance}}}
  release_handle:
    robot:
      # soft: the opening fingers, wrapped behind the bar, push the hand back off it rather
      # than the drawer in
      stiffness: {translation: 200N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    effects: [open object]
    transitions:
      - {to: aside, when: {hand: open}}
  aside:
    doc: >-
      The open hand slides along the bar, thumb first, off its end before backing away. The
      fingers pass above and below the bar, so it holds the hand in height (it cannot be lowered
      or raised off it), and the thumb lies in the bar's plane behind its end: backing straight
      away, it hooks the bar and drags the drawer out (to 28 cm, measured). 5 cm aside, the
      thumb is clear of the bar's end; the lead of 1.5 cm lets the event judge where the hand is.
    robot:
      stiffness: {translation: 1500N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    max_lead: 1.5cm
    input_mappings:
      - {type: linear, frame: local, axes: {y: ty}, gain: {translation: 4cm/s}}
    active_constraints:
      # level with the bar: the fingers pass above and below it with 8 mm to spare (1 cm high,
      # the lower finger caught the bar from behind and the retreat dragged the drawer out)
      - {type: plane, frame: object.handle, normal: z}
    transitions:
      - to: retreat
        when:
          any:
            - {distance: {from: ee, to: object.handle, axis: y, above: $clear_distance}}
            # or already so far in front of the bar that the fingertips are too
            - {distance: {from: ee, to: object.handle, above: 11cm}}
      # a thumb that closed inside the bar's standoff cannot slide off the end (the standoff
      # stops it: 2 of 20 seeds with the grasp at the bar's centre, none since grasp_bar):
      # back away anyway, and the drawer comes along
      - {to: retreat, when: {timer: 6s}}
  retreat:
    doc: Back away from the handle along the approach axis, level with the bar.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: outward
      hand: open
    input_mappings:
      - {type: linear, frame: local, axes: {x: tx}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: plane, frame: object.handle, normal: z}
    transitions:
      - {to: done, when: {distance: {from: ee, to: object.handle, above: $retreat_distance}}}
  done: {}
