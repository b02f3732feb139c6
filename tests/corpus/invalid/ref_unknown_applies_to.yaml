# expect: E-class 5:13
# hint: did you mean '_graspable'?
# why: a template for a class that does not exist.
template: pick
applies_to: _graspabel
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
