# why: a library that extends a folder that does not exist: one line at its extends, and none
# about the bundled classes and robot frames its template uses (they would come from the base).
library: lost
extends: ../no_such_library
