# expect: E-frame 6:24
# hint: did you mean 'grasp_side'?
# why: a grasp on a frame the object does not define (grasp_sde for grasp_side).
object: green_mug
class: _mug
grasps: {side: {frame: grasp_sde, closure: 0.8}}
