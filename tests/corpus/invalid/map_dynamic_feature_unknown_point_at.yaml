# expect: E-reference 11:75
# why: a dynamic feature frame pointing at a name the template does not bind ('opening' is a frame, written without 'target.').
template: pour
applies_to: _bottle
arguments: {target: _container}
start: tilt
end: done
states:
  tilt:
    input_mappings:
      - {type: tilt, frame: local, feature: {frame: object.tip, point_at: opening}, toward: target.opening}
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
