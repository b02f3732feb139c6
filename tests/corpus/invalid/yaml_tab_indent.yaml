# expect: E-tab 6:1
# why: a tab used for indentation; YAML allows only spaces.
class: _cup
extends: _mug
attributes:
	radius: 0.05
