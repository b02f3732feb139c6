# expect: E-frame 4:14
# why: the points a zone keeps out are frames of the robot file.
boundaries: chair
points: [ee, elbo]
zones:
  head: {sphere: {centre: [0, 0, 1.1], radius: 12cm}}
