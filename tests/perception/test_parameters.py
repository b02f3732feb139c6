"""The perception file: its values in SI units, defaults when absent, bad values refused."""

from __future__ import annotations

import math

import pytest

from sctkit.perception.parameters import (
    AnchoringParameters,
    OdometryParameters,
    PerceptionParameterError,
    anchoring_parameters,
    odometry_parameters,
)
from sctkit.runtime.library import RuntimeLibrary


def test_the_bundled_file_is_read_in_si_units(lib: RuntimeLibrary) -> None:
    assert lib.perception_source.endswith("perception.yaml")
    a = anchoring_parameters(lib)
    assert (a.min_distance, a.match_distance, a.rmse_scale) == pytest.approx((0.06, 0.15, 0.01))
    assert (a.arbitration_window, a.detection_window, a.forget_after) == (2.0, 5.0, 5.0)
    assert odometry_parameters(lib).ticks_per_rev == 4096


def test_defaults_when_absent() -> None:
    assert anchoring_parameters(None) == AnchoringParameters()
    assert odometry_parameters({"perception": "x"}) == OdometryParameters()


def test_units_are_converted() -> None:
    doc = {"anchoring": {"min_distance": "40mm", "forget_after": "2500ms"}}
    a = anchoring_parameters(doc)
    assert (a.min_distance, a.forget_after) == pytest.approx((0.04, 2.5))


@pytest.mark.parametrize(
    "block",
    [
        {"min_distance": math.nan},
        {"min_distance": "-6cm"},
        {"forget_after": "5kg"},
        {"min_distance": 0.1, "match_distance": 0.05},
        {"no_such_key": 1.0},
    ],
)
def test_bad_values_are_refused(block: dict[str, object]) -> None:
    with pytest.raises(PerceptionParameterError):
        anchoring_parameters({"anchoring": block})
