class: _loop_a
extends: _loop_c
