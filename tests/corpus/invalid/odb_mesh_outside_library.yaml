# expect: E-path 6:25
# expect: W-geometry 6:1
# why: a mesh path that climbs out of the library (path traversal) is refused.
object: green_mug
class: _mug
geometry: {mesh: {file: ../../../../etc/passwd}}
