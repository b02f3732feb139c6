# expect: E-required 3:1
# why: an object needs its class.
object: green_mug
doc: A green mug, but of which class?
attributes: {color: green}
