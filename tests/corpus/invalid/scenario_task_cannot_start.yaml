# expect: E-precondition 7:5
# why: a scenario whose second task cannot start after the first (closing a drawer that no task opened, the hand still holding the bottle), at the task's line.
scenario: out_of_order
world: kitchen
tasks:
  - {task: pick, object: lab_bottle}
  - {task: close_drawer, object: kitchen_drawer}
