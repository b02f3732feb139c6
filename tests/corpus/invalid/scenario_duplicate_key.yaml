# expect: E-duplicate-key 6:35
# why: a duplicate key in a scenario's task (read with positions, like every DSL file).
scenario: twice
world: kitchen
tasks:
  - {task: pick, object: red_mug, task: place}
