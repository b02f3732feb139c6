# why: a new class that lists a new template (the folder is validated together, in the context
# of the bundled library).
class: _tray
extends: _graspable
doc: A flat serving tray carried level with one hand at its rim.
attributes: {width: 0.40, depth: 0.30, height: 0.03, mass: 0.6, color: black}
frames:
  grasp_side: {xyz: [-0.22, 0, 0.02]}
  grasp_rim: {xyz: [-0.21, 0, 0.03], rpy: [0, 90deg, 0]}
  centre: {xyz: [0, 0, 0.03]}
grasps:
  rim: {frame: grasp_rim, closure: 0.6, force: 15N}
geometry: {box: {size: [0.30, 0.40, 0.03]}}
tasks: [carry_tray]
