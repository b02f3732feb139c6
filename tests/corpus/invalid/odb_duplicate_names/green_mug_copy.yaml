# a copy that forgot to rename the object
object: green_mug
class: _mug
attributes: {color: blue}
