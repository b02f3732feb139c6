# yaml-language-server: $schema=../../schemas/object.schema.json
# Object edan_hand: EDAN's DLR-Clash hand (§2).
object: edan_hand
class: _hand
doc: The DLR-Clash hand on EDAN's arm; the WSR records what it holds (§2.4.5).
