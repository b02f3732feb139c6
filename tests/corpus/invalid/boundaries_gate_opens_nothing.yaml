# expect: E-value 7:18
# why: a gate with no boundary to open is a mistake, not an opening.
boundaries: chair
zones:
  head: {sphere: {centre: [0, 0, 1.1], radius: 12cm}}
gates:
  mouth: {opens: []}
