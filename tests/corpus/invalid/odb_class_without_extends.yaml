# expect: E-parent 3:1
# why: a class file without 'extends': its own error, at its class line, not the type errors it causes in every file using its objects.
class: _mug

doc: A cylindrical drinking vessel with a handle; the hand wraps the body, not the handle.
attributes: {radius: 0.04, height: 0.10, mass: 0.30, color: white, capacity: 0.00030}
frames:
  grasp_side: {xyz: [-0.06, 0, 0.06]}   # palm 2 cm off the 4 cm radius; high enough that the wrist clears the table
  opening: {xyz: [0, 0, 0.10]}
grasps:
  side: {frame: grasp_side, closure: 0.8, force: 10N}
geometry: {cylinder: {radius: 0.04, height: 0.10}}
tasks: [drink_from_mug]
