# expect: E-yaml 4
# why: an unclosed quote runs to the end of the file; the error must point at a line of the file (where the quoted scalar starts), not at the line after the last one.
object: green_mug
doc: "a green mug
class: _mug
attributes: {color: green}
