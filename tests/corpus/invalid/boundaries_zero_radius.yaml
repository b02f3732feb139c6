# expect: E-value 5:48
# why: a sphere of zero radius keeps nothing out: a degenerate shape, refused at its radius.
boundaries: chair
zones:
  head: {sphere: {centre: [0, 0, 1.1], radius: 0cm}}
