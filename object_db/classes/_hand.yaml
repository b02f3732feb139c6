# yaml-language-server: $schema=../../schemas/class.schema.json
# Class _hand: the robot hand as a PDDL object (what holds what).
class: _hand
extends: _object
doc: >-
  A robot hand with one grasp synergy (the DLR-Clash hand of EDAN, §2); its pose is the EE
  frame of robot/edan.yaml, so it has no frames of its own.
attributes: {mass: 1.1, fingers: 3, max_force: 30.0, color: black}
geometry: {box: {size: [0.10, 0.12, 0.18]}}
state: {free: true}
