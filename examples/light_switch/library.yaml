# yaml-language-server: $schema=../../schemas/library.schema.json
# The example library of issue 21: a task none of the bundled ones resembles, written in YAML only.
library: light_switch
doc: >-
  Extends the bundled library (its object database, templates, vocabulary, robot and worlds are
  loaded first) with a wall switch, the press_switch template, the predicate switched_on, a
  tall blue cup and the kitchen world with both placed in it (replacing the bundled kitchen).
extends: bundled
