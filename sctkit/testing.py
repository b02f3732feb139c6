"""Helpers for tests: the staging functions of :mod:`sctkit.runtime.staging`, by their old
home's name."""

from sctkit.runtime.staging import (
    needs_held_object as needs_held_object,
)
from sctkit.runtime.staging import (
    put_in_hand as put_in_hand,
)
from sctkit.runtime.staging import (
    start_scripted as start_scripted,
)
from sctkit.runtime.staging import (
    task_bindings as task_bindings,
)
