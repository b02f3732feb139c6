# expect: E-encoding 3:25
# why: the column counts characters as editors show them, not bytes: two accented letters come before the 0xff byte.
doc: été mug with a bad � byte.
object: green_mug
class: _mug
