# expect: E-duplicate 7:3
# why: as vocab_duplicate_predicate, but this vocabulary's name sorts before the bundled 'edan': the duplicate must still be reported in the user's file, not in the bundled vocabulary it clashes with.
vocabulary: basics
predicates:
  stacked: {parameters: {top: _graspable, bottom: _graspable}}
  # clashes with edan's 'free'
  free: {parameters: {hand: _hand}}
