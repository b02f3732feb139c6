# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _bottle: a bottle to pour from and to drink from.
class: _bottle
extends: _container
doc: >-
  A 0.5 l bottle. Its tip is the feature frame of pour and drink_from_bottle (§2.6.1): the
  bottle is tilted about it, so the liquid leaves where the user aimed.
attributes:
  radius: 0.035
  height: 0.25
  neck_radius: 0.013
  mass: 0.55          # kg, filled
  color: clear
  capacity: 0.00050   # m^3 (500 ml)
frames:
  tip: {xyz: [0, 0, 0.25], doc: Centre of the mouth of the bottle; z along the bottle axis.}
  opening: {xyz: [0, 0, 0.25]}
  grasp_side: {xyz: [-0.055, 0, 0.12]}
  # from above: EE x (approach) points down, so pitch 90deg; the palm 2 cm above the tip
  grasp_top: {xyz: [0, 0, 0.27], rpy: [0, 90deg, 0], doc: Top grasp around the neck.}
grasps:
  side: {frame: grasp_side, closure: 0.75, force: 15N}
  top: {frame: grasp_top, closure: 0.9, force: 8N}
geometry: {cylinder: {radius: 0.035, height: 0.25}}
tasks: [pour, drink_from_bottle]
