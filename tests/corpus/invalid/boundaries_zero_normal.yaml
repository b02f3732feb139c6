# expect: E-value 5:44
# why: a plane's normal says which side is forbidden; a zero one says nothing.
boundaries: chair
zones:
  wall: {plane: {point: [0, 0, 0], normal: [0, 0, 0]}}
