object: tea_tray
class: _tray
doc: The tea tray of the kitchen.
attributes: {color: silver}
