# yaml-language-server: $schema=../../schemas/object.schema.json
# Object table: the kitchen table.
object: table
class: _table
doc: The kitchen table the mug and the bottle stand on.
