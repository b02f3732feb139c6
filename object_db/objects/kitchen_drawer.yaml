# yaml-language-server: $schema=../../schemas/object.schema.json
# Object kitchen_drawer: the top drawer of the kitchen counter.
object: kitchen_drawer
class: _drawer
doc: Top drawer of the kitchen counter, with a bar handle.
attributes: {color: oak}
