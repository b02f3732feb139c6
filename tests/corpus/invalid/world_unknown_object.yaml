# expect: E-object 6:3
# why: an instance named after no object of the database (and no 'object:' saying which it is).
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  blue_mug: {pose: {xyz: [0.8, 0, 0.75]}}
