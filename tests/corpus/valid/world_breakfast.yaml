# why: a second world: instances by object name and by 'object:', poses with units, instance
# states, positive facts and a goal with a negative literal.
world: breakfast
doc: The mug and the bottle on the table, the drawer closed.
instances:
  table: {pose: {xyz: [110cm, 0, 0]}}
  red_mug: {pose: {xyz: [0.85, -0.10, 0.75], rpy: [0, 0, 90deg]}, state: {filled: false}}
  second_mug: {object: red_mug, pose: {xyz: [0.85, 0.10, 750mm]}, state: {filled: true}}
  lab_bottle: {pose: {xyz: [0.85, -0.25, 0.75]}, state: {filled: true}}
  kitchen_drawer: {pose: {xyz: [0.60, 1.25, 0.62], rpy: [0, 0, -1.5708]}, state: {open: false}}
  edan_hand: {doc: Its pose is the EE frame.}
facts: [on red_mug table, on second_mug table, on lab_bottle table, free edan_hand]
goal: [drunk second_mug, filled red_mug, not open kitchen_drawer]
