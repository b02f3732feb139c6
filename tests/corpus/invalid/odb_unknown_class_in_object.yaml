# expect: E-class 5:8
# hint: did you mean '_mug'?
# why: an object of a class that does not exist (a typo of _mug).
object: green_mug
class: _mugg
