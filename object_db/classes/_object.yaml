# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _object: the root of the object database (§2.4.1); every class derives from it.
class: _object
doc: >-
  Anything the robot knows about a priori. Frames are poses in the object's origin frame
  (z up); vessels have their origin at the bottom centre, geometry primitives stand on it.
attributes: {mass: 1.0, color: grey}
