# expect: E-reference 7:19
# why: a gate names the zones it opens; a misspelt one is found with a suggestion.
boundaries: chair
zones:
  head: {sphere: {centre: [0, 0, 1.1], radius: 12cm}}
gates:
  mouth: {opens: [haed]}
