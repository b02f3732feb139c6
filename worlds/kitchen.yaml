# yaml-language-server: $schema=../schemas/world.schema.json
# World kitchen: EDAN in a kitchen with a table, a drawer, a fridge and the door to the hall.
world: kitchen
doc: >-
  World frame on the floor, z up; the wheelchair base starts at the origin facing +x. The
  table stands ahead (near edge at 0.70 m, top at 0.75 m) with the mug and the bottle on it
  22 cm from its edge (where the arm reaches them with the palm forward), the bottle 40 cm to
  the right of the mug, clear of the arm's home pose (palm at about
  (0.95, -0.32, 0.95) m); the counter with the drawer and the fridge line the left wall (+y),
  the door is in the far wall. Mug and bottle face the wheelchair with their -x
  side, where the side grasp is.
instances:
  table: {pose: {xyz: [1.10, 0, 0]}}
  # vary: how far sct sweep --vary moves them about where they stand (on the table's top)
  red_mug:
    pose: {xyz: [0.92, -0.10, 0.75]}
    vary: {x: [-3cm, 3cm], y: [-3cm, 3cm], yaw: [-15deg, 15deg]}
    state: {filled: false}
  lab_bottle:
    pose: {xyz: [0.92, -0.50, 0.75]}
    vary: {x: [-3cm, 3cm], y: [-3cm, 3cm], yaw: [-15deg, 15deg]}
    state: {filled: true}
  # front of the drawers and the fridge facing the room (-y): object x -> world -y
  kitchen_drawer: {pose: {xyz: [0.60, 1.25, 0.62], rpy: [0, 0, -90deg]}}
  fridge: {pose: {xyz: [-0.90, 1.45, 0], rpy: [0, 0, -90deg]}}
  # door in the far wall, user side facing the kitchen (-x): object x -> world -x
  room_door: {pose: {xyz: [-3.20, 0.60, 0], rpy: [0, 0, 0]}}
  edan_hand: {doc: Mounted on the arm; its pose is the EE frame (no pose here).}
facts: [on red_mug table, on lab_bottle table, free edan_hand]
# Pour the bottle into the mug, put the bottle back, drink from the mug and put it back:
# pick(lab_bottle) -> pour(lab_bottle, red_mug) -> place(lab_bottle, table) -> pick(red_mug)
# -> drink_from_mug(red_mug) -> place(red_mug, table).
goal: [filled red_mug, drunk red_mug, on lab_bottle table, on red_mug table]
