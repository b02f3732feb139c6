object: green_mug
class: _mug
attributes: {color: green}
