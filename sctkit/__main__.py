"""``python -m sctkit`` is ``sct``."""

from sctkit.cli.main import main

main()
