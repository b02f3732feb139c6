# yaml-language-server: $schema=../../schemas/object.schema.json
# Object lab_bottle: the filled bottle of the experiments.
object: lab_bottle
class: _bottle
doc: A clear 0.5 l plastic bottle with water; anchoring keeps its filled state (§2.4.4).
attributes: {color: clear}
state: {filled: true}
