# yaml-language-server: $schema=../schemas/template.schema.json
# SCT open_door: push a door open about its hinge and drive the wheelchair through (§2.3.1-2).
template: open_door
doc: >-
  The wheelchair stands on the door's centre line (dock). The user grasps the door handle,
  then pushes the door open on an arc about the hinge while whole-body control moves the
  wheelchair straight after the hand (§2.3.2), until the leaf is past square, out of the
  opening. The hand lets go; the elbow tucks in (compact, §2.3.1) and the user leads the hand
  along the opening's centre line, the wheelchair following it through the door frame.
applies_to: _door
arguments: {hand: _hand}
parameters:
  # the leaf swings into the opening's far side: at 60deg its edge is on the centre line, at
  # 90deg it is flush with the hinge post; pushed past square it clears the 0.71 m wheelchair
  pass_angle: 95deg
  touch_force: 3N
  on_line: 1cm           # the hand this near the centre line before the chair follows it
target: object.handle
dock: object.dock
pddl:
  precondition: [free hand, not open object]
  effect: [open object, passed object]
success:
  - joint: {of: object, above: 60deg}
  - no_contact:   # the hand on the leaf and its handle; on the frame only until it lets go
      with: object
      allow: [{robot: hand, on: moving}, {robot: hand, until: let_go}]
  - passed: {frame: base, plane: object, past: 30cm, width: object.width}   # the chair through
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
      whole_body: {enabled: false}
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: cone, frame: object.handle, axis: -x, half_angle: 20deg, orient: true}
    transitions:
      # on the first touch: the fingertips meet the leaf (or the bar) 4-10 cm before the palm
      # reaches the handle frame, where the commanded pose goes on to, and 800 N/m over that
      # pushed the door open (the latch holds 8 N at the handle) and the handle away before
      # the grasp. Only with the hand open: after a grasp closed on nothing the commanded
      # pose is still at the handle, and the closed hand reported 'empty' again at once
      - to: grasp_handle
        when:
          all:
            - {hand: open}
            - any:
                - {force: {above: $touch_force}}
                - {sensor: {name: tof, below: 2.5cm}}
                - {distance: {from: ee, to: object.handle, below: 5mm}}
  grasp_handle:
    robot:
      stiffness: {translation: 1000N/m, rotation: 80Nm/rad}
      damping: 0.7
      elbow: outward
      hand: {command: close, grasp: object.handle}
      whole_body: {enabled: false}
    transitions:
      - {to: push_open, when: {hand: grasped}}
      - {to: approach, when: {hand: empty}}
  push_open:
    doc: >-
      Horizontal input is projected on the handle's arc; the wheelchair drives straight after
      the hand when it leaves the arc r_x around the arm base (§2.3.2), and does not turn (the
      y boundaries lie beyond the hand's way): it stays on the centre line. r_x lies just
      inside the arm's reach towards the opening door (0.80 m): at 0.80 the boundary never
      engaged, the arm dragged the chair at full stretch and its wheels slipped, turning it up
      to 37 degrees. At 0.70 the chair came on so far that the opening leaf (15-30 degrees)
      passed 3 cm before the footrest's corner when the chair stood where r_x puts it, and
      met it after any lag; at 0.75 it passes 10 cm before it.
      Soft: the hand grasps the handle a few centimetres off its frame, off the arc the
      constraint keeps, and a stiff hand would push the chair aside with the difference; and
      the commanded pose leads the hand by at most 10 cm (40 N at this stiffness), so pushing
      on while the door or the chair lags does not wind the spring up.
    robot:
      stiffness: {translation: 400N/m, rotation: 40Nm/rad}
      damping: 0.7
      elbow: compact
      hand: hold
      whole_body: {enabled: true, x_min: 0.20, r_x: 0.75, y_min: -0.90, y_max: 0.90}
    max_lead: 10cm
    input_mappings:
      # the tangent of the circle (§2.6.1): x turns the hand about the hinge, with the door
      - {type: linear, frame: local, feature: object.hinge, axes: {x: rz}, gain: {rotation: 0.3rad/s}}
    active_constraints:
      - {type: arc, frame: object.hinge, axis: z, radius: object.handle_radius, range: [0, 110deg]}
    transitions:
      - {to: release_handle, when: {joint: {of: object, above: $pass_angle}}}
  release_handle:
    doc: The door stays open where it is (its latch friction); the wheelchair rests.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: compact
      hand: open
      whole_body: {enabled: false}
    effects: [open object]
    transitions:
      - {to: line_up, when: {hand: open}}
  line_up:
    doc: >-
      The open hand moves off the leaf onto the opening's centre line, palm forward, while
      the wheelchair backs straight off the door frame by 15-20 cm (the hand beyond 0.85 m
      of the arm's base): the pass then has room to turn the chair onto the centre line
      before its front corner reaches the posts. Following the hand through starts only once
      the measured hand is on the line.
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: compact
      # The push leaves the chair with the arm's base level with the posts and up to 10 cm
      # towards the hinge: 3-6 cm off the dock, 5-6 cm skidded during the push (measured).
      # Resting there, the leaf or the hinge post grazed the arm's base on 2 kitchen seeds
      # in 39 while the hand moved across (the chair's 9.5 cm to spare used up). The open
      # hand may catch on the handle it let go: that drag is no push to yield to (yielding,
      # the chair turned 38 degrees in a second, off the line, on a perceived kitchen seed)
      whole_body: {enabled: true, x_min: 0.85, r_x: 0.95, y_min: -0.90, y_max: 0.90, yields: false}
    active_constraints:
      # the command is in the chair's frame, so backing away drags the hand with it along
      # the line: from 0.6 m past the door plane on it stays (at 0 the chair backed 74 cm)
      - {type: line, frame: object.passage, axis: x, range: [0.6m, 1.25m]}
      - {type: orientation, frame: object.passage, lock: [rx, ry, rz]}
    transitions:
      # once the hand is on the line: the interpolator brings it there at ~9 cm/s, 5-6 s
      # from where the leaf leaves it. On a 3 s timer the hand was still 27 cm to the side
      # when pass began, the chair turned after it, and its front corner (the arm's base)
      # met the post (kitchen seed 14)
      - {to: pass, when: {sensor: {name: ee_lag, below: $on_line}}}
  pass:
    doc: >-
      The hand on the opening's centre line, palm forward; x leads it through. The wheelchair
      follows it out of r_x, turning while it is off the band y_min..y_max: 0.29 m left of the
      arm base, the hand 3.5 cm right of the chair's centre, so the chair's 0.32 m left and
      0.39 m right (the arm's base) clear the posts alike. r_x is where line_up leaves the
      hand (0.85 m): the chair comes on as fast as the hand leads it, and turns on the way
      (at 0.60 it surged 30 cm in 1.6 s and met the post before it had turned).
    robot:
      stiffness: {translation: 800N/m, rotation: 50Nm/rad}
      damping: 0.7
      elbow: compact
      whole_body: {enabled: true, x_min: 0.20, r_x: 0.85, y_min: 0.25, y_max: 0.32}
    input_mappings:
      - {type: linear, frame: local, feature: object.passage, axes: {x: tx}, gain: {translation: 8cm/s}}
    active_constraints:
      - {type: line, frame: object.passage, axis: x, range: [0, 1.25m]}
      - {type: orientation, frame: object.passage, lock: [rx, ry, rz]}
    transitions:
      - {to: follow, when: {distance: {from: ee, to: object.beyond, below: 2cm}}}
  follow:
    doc: >-
      The hand held at the end of its way, the wheelchair comes on after it until the hand is
      within r_x: through the door frame, its centre at 'past'; at most 10 s.
    robot:
      elbow: compact
      whole_body: {enabled: true, x_min: 0.20, r_x: 0.60, y_min: 0.25, y_max: 0.32}
    active_constraints:
      - {type: line, frame: object.passage, axis: x, range: [0, 1.25m]}
      - {type: orientation, frame: object.passage, lock: [rx, ry, rz]}
    transitions:
      - to: done
        when:
          any:
            - {timer: 10s}
            - {distance: {from: base, to: object.past, below: 15cm}}
  done:
    effects: [passed object]
