# expect: E-reference 10:12
# expect: E-object 11:26
# expect: E-reference 12:39
# expect: E-applies 13:12
# expect: E-ptype 14:45
# why: a scenario is a checked file kind: an unknown template, an instance the world lacks, an argument the template lacks, a task the object does not offer and an argument of the wrong class, each at its line.
scenario: broken
world: kitchen
tasks:
  - {task: pik, object: lab_bottle}
  - {task: pour, object: lab_botle, target: red_mug}
  - {task: place, object: lab_bottle, srface: table}
  - {task: open_door, object: red_mug}
  - {task: place, object: red_mug, surface: fridge}
