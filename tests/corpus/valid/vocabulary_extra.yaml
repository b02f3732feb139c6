# why: a second vocabulary adding a predicate over classes of the bundled database.
vocabulary: extra
doc: Predicates for stacking, beside the bundled 'edan' vocabulary.
predicates:
  stacked:
    parameters: {top: _graspable, bottom: _graspable}
    doc: top stands on bottom.
  clean: {parameters: {obj: _container}}
