# expect: E-unit 5:45
# why: a closure is a plain ratio; '80%' has a unit a ratio cannot have. Must be reported, not crash the check of the templates that use this grasp.
object: green_mug
class: _mug
grasps: {side: {frame: grasp_side, closure: 80%, force: 10N}}
