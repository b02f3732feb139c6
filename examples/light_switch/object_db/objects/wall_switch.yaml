# yaml-language-server: $schema=../../../../schemas/object.schema.json
# Object wall_switch: the light switch on the kitchen's left wall.
object: wall_switch
class: _switch
doc: The kitchen's light switch, on the left wall between the counter and the fridge.
state: {switched_on: false}
