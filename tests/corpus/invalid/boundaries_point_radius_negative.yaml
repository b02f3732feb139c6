# expect: E-value 5:7
# why: a robot point's radius is the size of the part around it: it cannot be negative.
boundaries: chair
points:
  ee: -12cm
  elbow: 8cm
zones:
  head: {sphere: {centre: [0, 0, 1.1], radius: 12cm}}
