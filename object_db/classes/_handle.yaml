# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _handle: things operated through a handle; parent of the articulated objects.
class: _handle
extends: _object
doc: >-
  Something with a handle bar on its front face (+x): a handle frame the EE is brought to and a
  handle grasp. Handles are localised by plane fitting rather than ICP (§2.4.3).
attributes: {handle_length: 0.12, handle_diameter: 0.012}
frames:
  # EE x (out of the palm) points into the object (-x), z up: yaw 180deg; the bar stands 3.5 cm
  # proud of the front face and the palm 2.5 cm in front of the bar.
  handle: {xyz: [0.06, 0, 0], rpy: [0, 0, 180deg], doc: EE pose of the handle grasp.}
grasps:
  handle: {frame: handle, closure: 0.9, force: 20N, doc: Hook grasp around the bar.}
geometry: {box: {size: [0.035, 0.12, 0.02]}}
