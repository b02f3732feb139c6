# expect: E-ptype 5:9
# why: 'open' applies to _articulated objects, not to a mug.
object: green_mug
class: _mug
state: {open: false}
