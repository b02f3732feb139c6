# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _surface: horizontal surfaces objects are picked from and placed on.
class: _surface
extends: _object
doc: A horizontal surface; its top frame is at the centre of the top face, z up.
attributes: {height: 0.75, length: 1.00, width: 0.60, mass: 20.0, color: white}
frames:
  top: {xyz: [0, 0, 0.75]}
geometry: {box: {size: [0.60, 1.00, 0.75]}}
