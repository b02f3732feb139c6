# expect: W-success 4:1
# why: a template that declares no success checks: its runs end 'done', never 'ok'.
# (the check names the template's own key)
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
start: approach
end: done
states:
  approach:
    transitions:
      - {to: done, when: {trigger: true}}
  done: {}
