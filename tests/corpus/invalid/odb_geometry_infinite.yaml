# expect: E-value 5:31
# why: an infinite radius is a number out of its meaningful range (E-value), not a unit problem.
object: green_mug
class: _mug
geometry: {cylinder: {radius: .inf, height: 0.1}}
