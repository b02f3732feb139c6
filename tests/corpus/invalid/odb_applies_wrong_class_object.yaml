# expect: E-applies 5:9
# why: a mug object lists 'pour', which applies to bottles. Only this is reported: the template must not also be instantiated for the mug (which would report every bottle frame pour uses as missing, in the bundled pour.yaml).
object: green_mug
class: _mug
tasks: [pour]
