# expect: E-yaml 5:8
# why: an unclosed flow sequence is not YAML; the error points at where the parser gave up.
class: _cup
tasks: [pick, place
extends: _mug
