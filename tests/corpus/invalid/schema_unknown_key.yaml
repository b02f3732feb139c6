# expect: E-key 5:1
# hint: did you mean 'attributes'?
# why: a misspelt top-level key is unknown, and the hint names the closest valid key.
class: _cup
atributes: {radius: 0.05}
extends: _mug
