# expect: E-value 7:9
# why: facts are positive (closed world): what is not stated is false, so 'not' is meaningless there.
world: breakfast
instances:
  red_mug: {pose: {xyz: [0.8, 0, 0.75]}}
  edan_hand: {}
facts: [not free edan_hand]
