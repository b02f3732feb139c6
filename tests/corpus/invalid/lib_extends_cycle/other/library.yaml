library: egg
extends: ..
