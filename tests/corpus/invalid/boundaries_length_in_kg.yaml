# expect: E-unit 5:33
# why: a zone's point is lengths; a mass is refused once, at the value, with the units to use.
boundaries: chair
zones:
  rod: {cylinder: {from: [0, 0, 1kg], to: [0, 0, 1], radius: 3cm}}
