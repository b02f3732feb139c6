# yaml-language-server: $schema=../../../schemas/scenario.schema.json
# Scenario blue_cup: the bundled mug templates, unchanged, with the example library's tall cup.
scenario: blue_cup
world: kitchen
doc: >-
  Pick the blue cup from the table, drink from it and put it back on the table. Run it with
  the example library: sct run --scenario examples/light_switch/scenarios/blue_cup.yaml
  --library examples/light_switch
tasks:
  - {task: pick, object: blue_cup}
  - {task: drink_from_mug, object: blue_cup}
  - {task: place, object: blue_cup, surface: table}
