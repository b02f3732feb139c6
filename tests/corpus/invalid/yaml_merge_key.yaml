# expect: E-yaml 7:3
# why: merge keys ('<<') are not supported: every key is written out.
object: green_mug
class: _mug
frames:
  a: &pose {xyz: [0, 0, 0.1]}
  <<: *pose
