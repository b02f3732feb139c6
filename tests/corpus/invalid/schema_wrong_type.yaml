# expect: E-type 6:8
# why: 'tasks' is a list of template names; a single string is the wrong type.
class: _cup
extends: _mug
doc: A cup.
tasks: drink_from_mug
