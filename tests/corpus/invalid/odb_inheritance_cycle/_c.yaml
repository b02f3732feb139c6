# the class that closes the cycle
class: _loop_c
extends: _loop_b
