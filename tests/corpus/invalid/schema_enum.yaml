# expect: E-enum 6:15
# hint: did you mean 'prismatic'?
# why: a joint type outside the closed vocabulary, with a did-you-mean.
class: _cabinet_drawer
extends: _drawer
joint: {type: prismatc, frame: slide, axis: x, range: [0, 0.40]}
