# expect: W-grasp-force 5:57
# why: the hand presses with at most 22 N at each fingertip (robot/edan.yaml); 40 N cannot be had.
object: green_mug
class: _mug
grasps: {side: {frame: grasp_side, closure: 0.8, force: 40N}}
