"""sctkit: author, validate, compile and run Shared Control Templates for assistive robots."""

__version__ = "0.1.0"
