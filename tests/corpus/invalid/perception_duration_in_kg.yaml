# expect: E-unit 6:17
# why: forget_after is a duration; a mass unit is as wrong as an unknown one.
# yaml-language-server: $schema=../schemas/perception.schema.json
perception: edan
anchoring:
  forget_after: 5kg
