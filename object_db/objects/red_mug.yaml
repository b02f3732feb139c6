# yaml-language-server: $schema=../../schemas/object.schema.json
# Object red_mug: EDAN's red mug (§2.4.1, §2.4.5).
object: red_mug
class: _mug
doc: The red mug of the experiments, slightly lower than the generic mug.
attributes: {color: red, height: 0.095}
frames:
  opening: {xyz: [0, 0, 0.095]}   # follows the height override
geometry: {cylinder: {radius: 0.04, height: 0.095}}
state: {filled: false}
