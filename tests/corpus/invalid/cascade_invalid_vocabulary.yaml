# expect: E-key 10:5
# why: a copy of the bundled vocabulary with one schema error (an unknown key). Only that error is reported: the predicates it defines must not all become unknown in every bundled file that uses them.
vocabulary: edan
doc: >-
  Symbolic state kept in the world state representation (§2.4.5) and used by task inference
  to offer only the tasks whose preconditions hold (§2.5).
predicates:
  free:
    parameters: {hand: _hand}
    dok: hand holds nothing.
  grasped:
    parameters: {obj: _graspable, hand: _hand}
    doc: obj is held by hand (e.g. grasped red_mug edan_hand after pick).
  "on":
    parameters: {obj: _graspable, surface: _surface}
    doc: obj stands on surface.
  filled:
    parameters: {obj: _container}
    doc: obj holds a liquid.
  drunk:
    parameters: {obj: _container}
    doc: the user has drunk from obj.
  open:
    parameters: {obj: _articulated}
    doc: obj (drawer, fridge, door) is open.
  passed:
    parameters: {door: _door}
    doc: the wheelchair has driven through door.
