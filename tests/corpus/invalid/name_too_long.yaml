# expect: E-schema 3:9
# why: a name of 100 characters: names are at most 64 (file names, PDDL names).
object: mmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmmm
class: _mug
