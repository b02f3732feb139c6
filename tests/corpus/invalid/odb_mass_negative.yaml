# expect: E-value 5:20
# why: a negative mass (kg): the simulation has no body of it; validate says so, not sct scene later.
object: red_mug
class: _mug
attributes: {mass: -0.3}
state: {filled: false}
