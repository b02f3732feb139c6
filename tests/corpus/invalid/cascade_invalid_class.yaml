# expect: E-key 5:1
# why: a copy of the bundled _mug with one schema error (an unknown key). Only that error is reported: the world that places red_mug (an object of _mug) must not report red_mug as an unknown object.
class: _mug
extends: _container
dok: A cylindrical drinking vessel with a handle; the hand wraps the body, not the handle.
attributes: {radius: 0.04, height: 0.10, mass: 0.30, color: white, capacity: 0.00030}
frames:
  grasp_side: {xyz: [-0.06, 0, 0.05]}   # palm 2 cm off the 4 cm radius, half-way up
  opening: {xyz: [0, 0, 0.10]}
grasps:
  side: {frame: grasp_side, closure: 0.8, force: 10N}
geometry: {cylinder: {radius: 0.04, height: 0.10}}
tasks: [drink_from_mug]
