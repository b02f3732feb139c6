# expect: E-override 7:15
# why: a joint's type cannot change once set: _door's revolute hinge cannot become prismatic.
class: _sliding_door
extends: _door
frames:
  slide: {xyz: [0, 0, 1.0]}
joint: {type: prismatic, frame: slide, axis: y, range: [0, 0.9]}
