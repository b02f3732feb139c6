# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _table: a kitchen or dining table.
class: _table
extends: _surface
doc: A table; origin at the floor below the centre of the top, x along its depth.
attributes: {height: 0.75, length: 1.20, width: 0.80, mass: 25.0, color: beige}
frames:
  top: {xyz: [0, 0, 0.75]}
geometry: {box: {size: [0.80, 1.20, 0.75]}}
