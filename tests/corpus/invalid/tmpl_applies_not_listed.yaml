# expect: E-applies 4:13
# why: the template applies to _container, but _container does not list it (only _mug does).
template: drink_from_mug
applies_to: _container
start: bring
end: done
states:
  bring:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
