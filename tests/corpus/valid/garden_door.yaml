# why: a second door: open_door is instantiated for it too; it narrows the joint range
# (same joint type) and overrides inherited attributes with values of the same type.
object: garden_door
class: _door
doc: The glass door to the garden; it opens only to 90deg.
attributes: {width: 0.80, color: glass, handle_radius: 0.74}
frames:
  hinge: {xyz: [0.02, 0.40, 1.05], rpy: [180deg, 0, -86deg]}
  handle: {xyz: [0.07, -0.33, 1.05], rpy: [0, 0, 180deg]}
joint: {type: revolute, frame: hinge, axis: z, range: [0, 90deg], damping: 4.0}
state: {passed: false, open: false}
