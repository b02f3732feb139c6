# yaml-language-server: $schema=../../schemas/object.schema.json
# Object room_door: the door from the kitchen to the hallway.
object: room_door
class: _door
doc: The kitchen door to the hallway, opening away from the kitchen.
attributes: {color: white}
