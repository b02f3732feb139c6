# expect: E-reserved 5:3
# why: a predicate named after a PDDL keyword (at, of timed literals).
vocabulary: extra
predicates:
  at: {parameters: {obj: _graspable, place: _surface}}
