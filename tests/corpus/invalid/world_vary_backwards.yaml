# expect: E-value 6:52
# why: a variation's range runs from its least to its largest offset; [3cm, -3cm] runs backwards.
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  red_mug: {pose: {xyz: [0.8, 0, 0.75]}, vary: {x: [3cm, -3cm]}}
