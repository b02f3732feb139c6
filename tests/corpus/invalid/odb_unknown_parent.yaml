# expect: E-parent 5:10
# hint: did you mean '_container'?
# why: a class extending a class that does not exist (a typo of _container).
class: _cup
extends: _contaner
