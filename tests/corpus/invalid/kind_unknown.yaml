# expect: E-kind 3:1
# why: the first key names the file kind; 'klass' is no kind (the hint says: did you mean 'class'?).
klass: _cup
extends: _mug
