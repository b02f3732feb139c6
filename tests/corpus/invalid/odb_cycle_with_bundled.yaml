# expect: E-cycle 5:10
# why: a copy of the bundled _graspable that extends _mug, closing a cycle through the bundled _container and _mug. The cycle is reported once, in the user's file that closes it, and not followed by errors about every predicate and template of the bundled classes in the cycle.
class: _graspable
# was: extends: _object
extends: _mug
frames:
  grasp_side: {xyz: [-0.05, 0, 0.05]}
grasps:
  side: {frame: grasp_side, closure: 0.7, force: 10N}
tasks: [pick, place]
