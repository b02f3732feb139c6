# expect: E-value 7:45
# why: a body segment whose capsule has one point for both ends has no axis: a ball is a sphere.
boundaries: chair
person:
  segments:
    torso: {capsule: {from: [0, 0, 0.6], to: [0, 0, 0.9], radius: 13cm}}
    head: {capsule: {from: [0, 0, 1.1], to: [0, 0, 1.1], radius: 9cm}}
