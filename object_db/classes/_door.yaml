# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _door: a room door pushed open and driven through.
class: _door
extends: _articulated
doc: >-
  A room door leaf (0.90 x 2.00 m), seen from the side it opens away from. Origin at the floor
  below the centre of the closed leaf, x towards the user, z up; hinged on the +y edge, handle
  on the -y edge. Assumes an unlatched door or a push plate: the lever is not modelled.
attributes:
  width: 0.90
  height: 2.00
  thickness: 0.04
  mass: 20.0
  color: white
  handle_radius: 0.7517  # m, hinge axis to the handle grasp: hypot(0.05, 0.75)
  # a vertical pull bar: the hand (palm upright) closes around it; a horizontal bar lies in
  # the fingers' closing plane and only the thumb met its end, so grasps missed or the hand
  # pressed on until the door swung open before it held it
  handle_axis: z
frames:
  # Hinge pin on the user-side face (x = 0.02) at handle height, so the handle's arc lies in its
  # xy plane. The door opens away (-x), clockwise seen from above, so the hinge z points down
  # (roll 180deg) to make opening a positive angle; x is turned to the handle grasp
  # (yaw atan2(-0.75, 0.05) = -86.19deg): joint angle 0 = closed.
  hinge: {xyz: [0.02, 0.45, 1.05], rpy: [180deg, 0, -86.19deg], doc: Hinge; z is the hinge axis.}
  # Handle 15 cm in from the leaf's -y edge, the palm 5 cm off the leaf face: pushed through
  # the frame on its arc, the hand and the wrist behind it pass beside the post at -0.45 (at
  # 7 cm in, the thumb and fingers, and then the wrist, caught on it at 3-20deg)
  handle: {xyz: [0.07, -0.30, 1.05], rpy: [0, 0, 180deg]}
  # Driving through: the opening's centre line (y = 0, between the posts at +-0.45), x
  # pointing through the door (-x). The wheelchair docks on it before the door (dock: 1.00 m
  # ahead of the leaf, the handle within the arm's reach across the chair's front), the hand
  # is led along it at handle height (passage), and the chair's centre is through the frame
  # once it is near `past` (its rear wheels, 0.37 m behind the centre, past the posts). All four
  # lie 3.5 cm towards -y: the chair is 0.71 m wide but not symmetric (0.39 m to the arm's
  # side, 0.32 m to the other), so this centres its width, 9.5 cm to spare on either side.
  dock: {xyz: [1.00, -0.035, 0], rpy: [0, 0, 180deg], doc: Where the wheelchair stands to open the door.}
  passage: {xyz: [0, -0.035, 1.05], rpy: [0, 0, 180deg], doc: The opening's centre; x through it.}
  beyond: {xyz: [-1.25, -0.035, 1.05], rpy: [0, 0, 180deg], doc: The end of the hand's way through.}
  past: {xyz: [-0.55, -0.035, 0], rpy: [0, 0, 180deg], doc: The wheelchair's centre once through.}
geometry: {box: {size: [0.04, 0.90, 2.00]}}
# friction: the latch, modelled as 6 Nm of static friction (8 N at the handle): a hand
# touching the handle does not push the door open, the push_open state's stiffness does
joint: {type: revolute, frame: hinge, axis: z, range: [0, 110deg], damping: 5.0, friction: 6.0}
state: {passed: false}
tasks: [open_door]
