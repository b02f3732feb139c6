# why: numbers in exponent notation are numbers: 3e-5 (written as in JSON and YAML 1.2) is a
# capacity like 0.00003, not a string, so it overrides the inherited number without changing type.
class: _thimble
extends: _mug
doc: A very small cup.
attributes: {capacity: 3e-5, radius: 1e-2}
