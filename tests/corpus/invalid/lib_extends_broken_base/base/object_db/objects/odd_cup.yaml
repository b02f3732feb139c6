object: odd_cup
class: _cupp
