# expect: E-empty 1:1
# why: a file with only comments holds no document.
