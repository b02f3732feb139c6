# why: a library that extends a folder which is not a library (no object_db/, templates/, ...,
# nor library.yaml): one line at its extends.
library: astray
extends: plain
