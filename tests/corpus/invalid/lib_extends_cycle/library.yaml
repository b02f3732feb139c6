# why: two libraries that extend each other (this one extends other/, other/ extends this one):
# one line, at the extends of the library checked, naming the cycle.
library: chicken
extends: other
