# expect: E-value 6:52
# why: a variation moves an object about where the world puts it, within a metre; 5 m is another world.
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  red_mug: {pose: {xyz: [0.8, 0, 0.75]}, vary: {y: [0, 5m]}}
