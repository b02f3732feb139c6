class: _loop_b
extends: _loop_a
