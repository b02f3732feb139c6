# why: a new object of class _mug: it inherits _mug's frames and grasps and gets pick, place,
# release and drink_from_mug; sizes are overridden with units, the frames follow them.
object: blue_cup
class: _mug
doc: A blue cup, a little wider and taller than the generic mug.
attributes: {color: blue, radius: 0.045, height: 0.11, mass: 0.25}   # attributes are SI numbers
frames:
  grasp_side: {xyz: [-6.5cm, 0, 55mm]}
  opening: {xyz: [0, 0, 11cm], rpy: [0, 0, 0deg]}
grasps:
  side: {frame: grasp_side, closure: 0.85, force: 12N, doc: A firmer grip for the wider body.}
geometry: {cylinder: {radius: 4.5cm, height: 11cm}}
state: {filled: true}
