# expect: E-frame 14:41
# message: object 'red_mug' \(class _mug\)
# why: a template frame that one object it applies to lacks: bottles have a tip, mugs do not. Reported at the template's line, naming the object and its class.
template: pick
applies_to: _graspable
start: approach
end: done
states:
  approach:
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty, z: tz}}
    transitions:
      - to: done
        when: {distance: {from: ee, to: object.tip, below: 2cm}}
  done: {}
