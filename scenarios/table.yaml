# yaml-language-server: $schema=../schemas/scenario.schema.json
# Scenario table: the part of the spec's kitchen that runs in simulation today.
scenario: table
world: kitchen
doc: >-
  Pick the bottle from the table, pour into the red mug and put the bottle back where it stood,
  then pick the mug and put it back. The full kitchen sequence (with drinking, the drawer, the
  fridge and the door) is scenarios/kitchen.yaml.
tasks:
  - {task: pick, object: lab_bottle}
  - {task: pour, object: lab_bottle, target: red_mug}
  - {task: place, object: lab_bottle, surface: table}
  - {task: pick, object: red_mug}
  - {task: place, object: red_mug, surface: table}
