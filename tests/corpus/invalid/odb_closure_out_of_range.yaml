# expect: E-value 5:45
# why: a grasp's closure is 0 (open) to 1 (closed); 1.5 is out of range.
object: green_mug
class: _mug
grasps: {side: {frame: grasp_side, closure: 1.5}}
