# Scenario table: the part of the spec's kitchen that runs in simulation today.
scenario: table
world: kitchen
doc: >-
  Pick the bottle from the table and put it back where it stood, then the same with the red
  mug. The full kitchen sequence (pouring, drinking, the drawer, the fridge, the door) is in
  scenarios/kitchen.yaml.
tasks:
  - {task: pick, object: lab_bottle}
  - {task: place, object: lab_bottle, surface: table}
  - {task: pick, object: red_mug}
  - {task: place, object: red_mug, surface: table}
