# expect: E-tag 5:6
# why: a !!python/object tag would run code in an unsafe loader; only plain data is read.
object: green_mug
class: _mug
doc: !!python/object/apply:os.system ["echo pwned"]
