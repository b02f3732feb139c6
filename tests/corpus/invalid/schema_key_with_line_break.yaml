# expect: E-schema 5
# why: a quoted attribute name holding a line break is not a valid name; its diagnostic must still be one line (the name shown escaped), or editors and scripts that read file:line:col lines break.
object: green_mug
class: _mug
attributes: {"colo\nr": red}
