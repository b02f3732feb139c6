# expect: E-predicate 6:9
# hint: did you mean 'filled'?
# why: an initial state naming a predicate that is not in the vocabulary (filed for filled).
object: green_mug
class: _mug
state: {filed: true}
