# expect: E-applies 6:9
# why: a surface lists 'pick', which applies to _graspable; _shelf does not derive from it.
class: _shelf
extends: _surface
frames: {top: {xyz: [0, 0, 1.2]}}
tasks: [pick]
