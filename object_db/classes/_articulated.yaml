# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _articulated: objects with one joint, opened and closed through their handle.
class: _articulated
extends: _handle
doc: >-
  An object with one joint moving its handle: a drawer slides (prismatic), doors and fridges
  swing (revolute). Each subclass sets its `joint`, since a joint's type cannot change once
  set; the handle frame rides on the moving part, the slide and hinge frames stay fixed.
attributes: {mass: 5.0}
state: {open: false}
