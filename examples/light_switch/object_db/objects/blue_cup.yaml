# yaml-language-server: $schema=../../../../schemas/object.schema.json
# Object blue_cup: a tall, narrow cup; the bundled templates of _mug serve it unchanged.
object: blue_cup
class: _mug
doc: >-
  A tall narrow cup (3 cm radius, 14 cm high). Its frames follow its geometry: the palm 2 cm
  off its 3 cm radius at the mug's grasp height, the opening at its 14 cm rim.
attributes: {color: blue, radius: 0.03, height: 0.14, mass: 0.25}
frames:
  grasp_side: {xyz: [-5cm, 0, 6cm]}
  opening: {xyz: [0, 0, 14cm]}
geometry: {cylinder: {radius: 3cm, height: 14cm}}
state: {filled: true}
