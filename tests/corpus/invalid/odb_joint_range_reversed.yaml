# expect: E-value 5:56
# why: a joint range is [lower, upper] with lower < upper.
class: _cabinet_drawer
extends: _drawer
joint: {type: prismatic, frame: slide, axis: x, range: [0.40, 0]}
