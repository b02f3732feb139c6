# expect: E-duplicate 6:3
# why: a second vocabulary that defines a predicate the bundled one (edan) already has.
vocabulary: extra
predicates:
  stacked: {parameters: {top: _graspable, bottom: _graspable}}
  free: {parameters: {hand: _hand}}
