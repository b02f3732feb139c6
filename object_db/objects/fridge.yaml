# yaml-language-server: $schema=../../schemas/object.schema.json
# Object fridge: the kitchen fridge.
object: fridge
class: _fridge
doc: A free-standing kitchen fridge with a vertical bar handle.
attributes: {color: white}
