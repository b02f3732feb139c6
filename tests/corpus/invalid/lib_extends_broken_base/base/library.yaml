library: sand
extends: bundled
