# expect: E-duplicate-key 6:1
# why: the same key twice in one mapping is refused instead of silently keeping the last one.
object: green_mug
class: _mug
attributes: {color: green}
attributes: {color: blue}
