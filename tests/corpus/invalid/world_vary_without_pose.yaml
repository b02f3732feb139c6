# expect: E-value 6:13
# why: an instance can only vary a pose it has; the mug here has none.
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  red_mug: {vary: {x: [-3cm, 3cm]}}
