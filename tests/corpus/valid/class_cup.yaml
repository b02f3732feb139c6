# why: a new class below _mug: it overrides attributes with values of the same type, replaces a
# frame and the geometry, and adds a task the bundled library defines (pick is inherited already,
# so listing it again is harmless).
class: _cup
extends: _mug
doc: A small cup without a handle.
attributes: {radius: 0.035, height: 0.08, capacity: 0.00020, color: white}
frames:
  opening: {xyz: [0, 0, 8cm]}
  grasp_side: {xyz: [-55mm, 0, 4cm]}
geometry: {cylinder: {radius: 3.5cm, height: 8cm}}
tasks: [pick]
