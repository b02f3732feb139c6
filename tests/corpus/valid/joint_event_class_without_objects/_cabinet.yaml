# why: a class with a prismatic joint and no objects yet, and a template for it whose joint
# event has a length threshold. The joint's type is known from the class, so 1cm is right.
class: _cabinet
extends: _articulated
doc: A cabinet whose front slides out.
frames:
  slide: {xyz: [0.25, 0, 0.40]}
joint: {type: prismatic, frame: slide, axis: x, range: [0, 0.35]}
tasks: [close_cabinet]
