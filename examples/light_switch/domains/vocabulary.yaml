# yaml-language-server: $schema=../../../schemas/vocabulary.schema.json
# The example library's predicates, beside the bundled 'edan' vocabulary.
vocabulary: light_switch
doc: What pressing a switch changes in the world state.
predicates:
  switched_on:
    parameters: {obj: _switch}
    doc: obj (a wall switch) has been pressed, so the light it controls is on.
