# expect: E-unit 5:21
# why: a robot file whose name sorts after the bundled 'edan' is still the user's file: its mistakes (an unknown unit) must be reported, not silently skipped.
robot: zeta
frames:
  cam: {xyz: [0, 0, 1furlong]}
