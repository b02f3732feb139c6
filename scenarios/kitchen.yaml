# yaml-language-server: $schema=../schemas/scenario.schema.json
# Scenario kitchen: the spec's kitchen sequence (§3), one task after the other.
scenario: kitchen
world: kitchen
doc: >-
  Pick the bottle, pour into the mug, put the bottle back, pick the mug, drink from it, put it
  back; open and close the drawer, open the fridge, open the door and drive through it. The
  chair drives to the drawer, the fridge and the door. After a task fails the next ones still
  run while their precondition holds.
tasks:
  - {task: pick, object: lab_bottle}
  - {task: pour, object: lab_bottle, target: red_mug}
  - {task: place, object: lab_bottle, surface: table}
  - {task: pick, object: red_mug}
  - {task: drink_from_mug, object: red_mug}
  - {task: place, object: red_mug, surface: table}
  - {task: open_drawer, object: kitchen_drawer}
  - {task: close_drawer, object: kitchen_drawer}
  - {task: open_fridge, object: fridge}
  - {task: open_door, object: room_door}
