# expect: E-template 5:25
# why: a class lists a template that does not exist.
class: _cup
extends: _mug
tasks: [drink_from_mug, drink_from_cup]
