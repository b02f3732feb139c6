# expect: E-override 5:22
# why: an attribute inherited as a number (radius of _mug) cannot become a string.
class: _cup
extends: _mug
attributes: {radius: small}
