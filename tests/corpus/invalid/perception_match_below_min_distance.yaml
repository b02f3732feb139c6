# expect: E-value 7:19
# why: a detection nearer than min_distance to an anchor must be able to match it.
# yaml-language-server: $schema=../schemas/perception.schema.json
perception: edan
anchoring:
  min_distance: 6cm
  match_distance: 4cm
