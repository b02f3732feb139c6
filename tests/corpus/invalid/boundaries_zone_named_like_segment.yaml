# expect: E-duplicate 8:3
# why: every body segment is a zone already; a zone of the same name would make a gate that opens it ambiguous.
boundaries: chair
person:
  segments:
    head: {sphere: {centre: [0, 0, 1.1], radius: 9cm}}
zones:
  head:
    plane: {point: [0, 0, 0], normal: [1, 0, 0]}
