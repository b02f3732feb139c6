# expect: E-value 6:17
# why: a quantity with a unit keeps the bounds the schema gives plain numbers.
# yaml-language-server: $schema=../schemas/perception.schema.json
perception: edan
anchoring:
  min_distance: -6cm
