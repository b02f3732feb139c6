# why: a library extending a library with an error of its own (an object of an unknown class in
# base/): that error is the base's, not this library's; it is said once, at the extends naming
# the base. The object of this library (of a bundled class, through the base) is fine.
library: on_sand
extends: base
