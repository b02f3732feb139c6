# yaml-language-server: $schema=../../../../schemas/class.schema.json
# Class _switch: a wall switch, a spring-loaded push button on a plate.
class: _switch
extends: _articulated
doc: >-
  A push button on a plate on a wall. Origin at the bottom centre of the button's cap, x out of
  the wall, z up. The cap (the box) slides into the wall along the joint's -x and springs back
  when released; the plate (the housing round the back 2 cm of the box, 2 cm plates) stays. The
  cap's face is at x = 0.025, 3 cm proud of the plate, so the open hand presses it with the palm
  while thumb and fingers pass beside the 6 cm plate. No handle bar: it is pushed, not grasped.
attributes:
  travel: 0.01          # m, how far the cap goes in (= the joint range)
  housing_depth: 0.02   # m of the box held in the plate; the other 3 cm stand proud of it
  handle_length: 0.0    # no bar
  mass: 0.02            # kg, the cap
  color: white
frames:
  # the joint and the push's line: the centre of the cap's face, x out of the wall
  slide: {xyz: [0.025, 0, 0.01], doc: Centre of the cap's face at rest; x out of the wall.}
  # the EE pressing it: the palm's face on the cap, EE x into the wall, z up (thumb and
  # fingers, 14 cm apart, pass either side of the 6 cm plate)
  press: {xyz: [0.025, 0, 0.01], rpy: [0, 0, 180deg], doc: EE pose with the palm on the cap.}
  # the target: the palm lined up 3 cm in front of the cap. The fingertips reach 10 cm past
  # the palm, so the hand reaching for the task (10 cm in front of its target) sweeps across
  # 3 cm clear of the cap, not through its face
  handle: {xyz: [0.055, 0, 0.01], rpy: [0, 0, 180deg], doc: The palm lined up in front of the cap.}
  # where the chair stands: facing the wall, the cap's face 1.00 m ahead of its centre and
  # 14 cm to the left of it (18 cm left of the arm), so that the hand, parked ahead of the chair,
  # arrives beside the plate and not in it (only x, y and the heading are used)
  dock: {xyz: [1.025, -0.14, 0], rpy: [0, 0, 180deg], doc: Where the wheelchair stands to press it.}
geometry: {box: {size: [0.05, 0.02, 0.02]}}
# stiffness 300 N/m: 1.8 N at 6 mm, 3 N at the stop; damping near critical for the 20 g cap
joint: {type: prismatic, frame: slide, axis: -x, range: [0, 0.01], damping: 3.0, stiffness: 300N/m}
tasks: [press_switch]
