# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _container: graspable vessels that can hold a liquid (mugs, cups, bottles).
class: _container
extends: _graspable
doc: >-
  A cylindrical vessel with an opening at the top. The spec's polymorphism example (§2.4.1):
  the same release SCT is inherited by every container and instantiated with its frames.
attributes: {capacity: 0.00030}   # m^3 (300 ml)
frames:
  opening: {xyz: [0, 0, 0.10], doc: Centre of the rim; z points out of the vessel.}
state: {filled: false}
tasks: [release]
