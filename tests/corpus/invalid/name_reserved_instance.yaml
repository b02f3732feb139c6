# expect: E-reserved 5:3
# why: a world instance named after PDDL's root type ('object').
world: reserved
instances:
  object: {object: red_mug, pose: {xyz: [0.9, 0, 0.75]}}
