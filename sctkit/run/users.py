"""The simulated person as ``--user`` names them: a model, and the interface they work through.

``NAME[:key=value,...]`` is a model of :mod:`sctkit.run.person` with fields overridden;
``semg`` and ``hybrid`` are the default person through the sEMG (or joystick + sEMG) decoder,
``tablet`` the default person who selects every task on the tablet view (each with the same
``:key=value`` overrides of the default model). ``sct run`` and ``sct sweep`` read it alike.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from sctkit.run.person import UserModel, parse_user_model

INTERFACES = ("semg", "hybrid", "tablet")
"""``--user`` kinds that are the default person behind an interface."""


def user_model(text: str) -> tuple[str | None, UserModel]:
    """``(interface or None, the model)`` of a ``--user`` value.

    Raises:
        UsageError: An unknown model or field, or a value that is not a number.
    """
    kind, _, rest = text.partition(":")
    if kind in INTERFACES:
        return kind, parse_user_model(f"default:{rest}" if rest else "default")
    return None, parse_user_model(text)


def decoder(kind: str | None, seed: int) -> Any:
    """The sEMG interface of ``semg``/``hybrid`` (its decoder trained on a synthetic session
    of ``seed``), or None."""
    if kind not in ("semg", "hybrid"):
        return None
    from sctkit.emg.source import SemgInterface

    return SemgInterface(hybrid=kind == "hybrid", seed=seed)


def tablet_wrap(sim: Any, view: Any = None) -> Callable[[Any], Any]:
    """Puts each task's simulated user behind the tablet: a person who selects the task on
    ``view`` (a served page's model, or one nobody sees, fed by ``sim``'s observers)."""
    from sctkit.gui.person import NEAR, TabletUser
    from sctkit.gui.tablet import TabletModel

    if view is None:
        view = TabletModel()
        sim.observers.append(view)

    def wrap(user: Any) -> Any:
        return TabletUser(user, sim, view, near=NEAR)

    return wrap
