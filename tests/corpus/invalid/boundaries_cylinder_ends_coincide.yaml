# expect: E-value 5:41
# why: a cylinder whose two end faces are at the same point has no axis.
boundaries: chair
zones:
  rod: {cylinder: {from: [0, 0, 1], to: [0, 0, 1], radius: 3cm}}
