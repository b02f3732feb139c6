# expect: E-class 6:51
# hint: did you mean '_graspable'?
# why: a predicate parameter of a class that does not exist.
vocabulary: extra
predicates:
  stacked: {parameters: {top: _graspable, bottom: _graspabel}}
