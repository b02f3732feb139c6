# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _fridge: a fridge whose door swings open towards the user.
class: _fridge
extends: _articulated
doc: >-
  A fridge. Origin at the floor below the centre of the cabinet, x out of the door, z up; the
  door (hinged on the +y edge) is pulled open towards +x, handle on the -y edge.
attributes:
  width: 0.60
  depth: 0.65
  height: 1.80
  mass: 60.0
  color: white
  handle_radius: 0.553   # m, hinge axis to the handle grasp: hypot(0.06, 0.55)
frames:
  # Hinge pin at the front +y corner, at handle height so the handle's arc lies in its xy
  # plane; x turned to the handle grasp (atan2(-0.55, 0.06) = -83.8deg), so a positive angle
  # about z swings the door out (+x): joint angle 0 = closed.
  hinge: {xyz: [0.325, 0.30, 1.10], rpy: [0, 0, -83.8deg], doc: Hinge; z is the hinge axis.}
  handle: {xyz: [0.385, -0.25, 1.10], rpy: [0, 0, 180deg]}
geometry: {box: {size: [0.65, 0.60, 1.80]}}
joint: {type: revolute, frame: hinge, axis: z, range: [0, 100deg], damping: 2.0}
tasks: [open_fridge]
