# expect: E-ptype 7:9
# why: the arguments of 'on' are swapped: a table is no graspable object, a mug no surface.
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  red_mug: {pose: {xyz: [0.8, 0, 0.75]}}
facts: [on table red_mug]
