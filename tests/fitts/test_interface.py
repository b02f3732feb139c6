"""The interfaces between the simulated person and the robot (no physics here)."""

from __future__ import annotations

import sys
import types
from typing import Any, ClassVar

import numpy as np
import pytest

from sctkit.errors import UsageError
from sctkit.fitts.interface import INTERFACES, Joystick, make_interface


def test_joystick_passes_the_command_through() -> None:
    u = np.array([0.3, -1.0, 0.5])
    out, trigger = make_interface("joystick").decode(u, True, 1.0)
    assert np.array_equal(out, u) and out is not u and trigger is True
    assert isinstance(make_interface("joystick"), Joystick)


def test_unknown_interface_lists_the_known_ones() -> None:
    with pytest.raises(UsageError, match="unknown interface 'emg'; interfaces: joystick, semg"):
        make_interface("emg")
    assert set(INTERFACES) == {"joystick", "semg", "hybrid"}


class _StubSemg:
    """Stands in for sctkit.emg.source.SemgInterface (built concurrently by another part of
    issue 7): records how it is made and called."""

    made: ClassVar[list[dict[str, Any]]] = []

    def __init__(self, *, hybrid: bool, seed: int) -> None:
        self.made.append({"hybrid": hybrid, "seed": seed})

    def decode(self, u: Any, trigger: bool, time: float) -> tuple[Any, bool]:
        out = np.asarray(u, float).copy()
        out[2] *= 0.5
        return out, trigger


def test_semg_and_hybrid_come_from_sctkit_emg_source(monkeypatch: pytest.MonkeyPatch) -> None:
    stub = types.ModuleType("sctkit.emg.source")
    stub.SemgInterface = _StubSemg  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "sctkit.emg.source", stub)
    _StubSemg.made.clear()
    hybrid = make_interface("hybrid", seed=4)
    semg = make_interface("semg", seed=5)
    assert _StubSemg.made == [{"hybrid": True, "seed": 4}, {"hybrid": False, "seed": 5}]
    out, _ = hybrid.decode(np.array([0.2, 0.4, 0.8]), False, 0.0)
    assert np.allclose(out, [0.2, 0.4, 0.4])
    assert isinstance(semg, _StubSemg)


def test_a_missing_semg_module_is_one_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "sctkit.emg.source", None)  # import fails
    with pytest.raises(UsageError, match="--interface hybrid: the sEMG interface is not avail"):
        make_interface("hybrid")
