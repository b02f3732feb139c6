# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _graspable: objects the hand can pick up, carry and put down.
class: _graspable
extends: _object
doc: >-
  A rigid object small and light enough for the one-synergy hand (§2.3): it is picked from a
  surface with a side grasp and placed back on one.
attributes: {mass: 0.20, radius: 0.03, height: 0.10}
frames:
  # EE pose of the side grasp (see robot/edan.yaml `ee`): the EE x axis (out of the palm) points
  # at the object's axis, z up; the palm stays 2 cm off the surface so the fingers can wrap.
  grasp_side: {xyz: [-0.05, 0, 0.05], doc: Side grasp approached from the object's -x side.}
grasps:
  side: {frame: grasp_side, closure: 0.7, force: 10N, doc: Power grasp around the body.}
geometry: {cylinder: {radius: 0.03, height: 0.10}}
tasks: [pick, place]
