# expect: E-predicate 8:9
# hint: did you mean 'on'?
# why: a fact with a predicate that is not in the vocabulary ('onn' for 'on').
world: breakfast
instances:
  table: {pose: {xyz: [1.1, 0, 0]}}
  red_mug: {pose: {xyz: [0.8, 0, 0.75]}}
facts: [onn red_mug table]
