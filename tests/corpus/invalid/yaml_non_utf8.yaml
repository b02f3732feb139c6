# expect: E-encoding 3:23
# why: one 0xff byte (not UTF-8) in an otherwise ASCII file.
doc: A mug with a bad ÿ byte.
object: green_mug
class: _mug
