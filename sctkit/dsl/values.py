"""Reading typed values out of documents: quantities, poses, literals, with diagnostics."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

from sctkit.dsl.diagnostics import Mark, Report, did_you_mean
from sctkit.dsl.poses import canonical, round_vec, rpy_to_quat
from sctkit.dsl.units import is_known_unit, parse_quantity, unit_of
from sctkit.dsl.yaml_loader import Document, Path_

_PARAM = re.compile(r"^\$([a-z][a-z0-9_]*)$")
_ATTR = re.compile(r"^([a-z][a-z0-9_]*)\.([a-z][a-z0-9_]*)$")


class LiteralRef(NamedTuple):
    """A parsed PDDL literal as written: ``not grasped object hand``."""

    positive: bool
    predicate: str
    args: tuple[str, ...]


def parse_literal(text: str) -> LiteralRef:
    """Split a literal string (already checked against the schema's pattern)."""
    words = text.split()
    positive = True
    if words and words[0] == "not":
        positive, words = False, words[1:]
    return LiteralRef(positive, words[0] if words else "", tuple(words[1:]))


def format_literal(lit: LiteralRef) -> str:
    return ("not " if not lit.positive else "") + " ".join((lit.predicate, *lit.args))


AttributeLookup = Callable[[str, str, Mark], float | None]
"""Resolves ``binding.attribute`` to a number (or reports why not and returns None)."""


@dataclass
class ValueReader:
    """Converts quantities of one document to SI, reporting every problem to ``report``."""

    doc: Document
    report: Report
    parameters: Mapping[str, Any] | None = None
    """Template parameters usable as ``$name``."""
    attribute: AttributeLookup | None = None
    """How to resolve ``object.attribute`` (None: references are not allowed here)."""

    def quantity(self, path: Path_, kind: str, value: Any = None) -> float | None:
        """The quantity at ``path`` in SI units (or None after reporting the problem)."""
        if value is None:
            value = _get(self.doc.data, path)
        mark = self.doc.mark(path)
        if isinstance(value, str):
            m = _PARAM.match(value.strip())
            if m:
                return self._parameter(m.group(1), kind, mark)
            m = _ATTR.match(value.strip())
            if m:
                if self.attribute is None:
                    self.report.error(
                        "E-reference", f"'{value}': attribute references are not allowed here", mark
                    )
                    return None
                return self.attribute(m.group(1), m.group(2), mark)
        q = parse_quantity(value, kind)
        if q.error is not None:
            self.report.error(q.code, q.error, mark, q.hint)
        return q.value

    def _parameter(self, name: str, kind: str, mark: Mark) -> float | None:
        params = self.parameters or {}
        if name not in params:
            self.report.error(
                "E-param",
                f"parameter '${name}' is not declared",
                mark,
                did_you_mean(name, params) if params else "declare it under 'parameters:'",
            )
            return None
        q = parse_quantity(params[name], kind)
        if q.error is not None:
            unit = unit_of(params[name])
            if unit is not None and not is_known_unit(unit):
                return None  # reported where the parameter is defined (check_parameters)
            self.report.error(q.code, f"parameter '${name}': {q.error}", mark, q.hint)
        return q.value

    def quantities(self, path: Path_, kind: str) -> list[float] | None:
        """A list of quantities (e.g. ``xyz``), or None if any is bad."""
        items = _get(self.doc.data, path) or []
        out = [self.quantity((*path, i), kind, v) for i, v in enumerate(items)]
        return None if any(v is None for v in out) else [float(v) for v in out if v is not None]

    def pose(self, path: Path_) -> dict[str, list[float]] | None:
        """A pose ``{xyz, rpy}`` as ``{"xyz": [...], "quat": [w, x, y, z]}`` (SI, byte-stable)."""
        data = _get(self.doc.data, path) or {}
        xyz = self.quantities((*path, "xyz"), "length") if "xyz" in data else [0.0, 0.0, 0.0]
        rpy = self.quantities((*path, "rpy"), "angle") if "rpy" in data else [0.0, 0.0, 0.0]
        if xyz is None or rpy is None:
            return None
        return {"xyz": round_vec(xyz), "quat": list(canonical(rpy_to_quat(*rpy)))}

    def positive(self, path: Path_, kind: str, *, allow_zero: bool = False) -> float | None:
        """A quantity that must be > 0 (or >= 0)."""
        v = self.quantity(path, kind)
        if v is not None and (v < 0 or (v == 0 and not allow_zero)):
            what = "non-negative" if allow_zero else "positive"
            written = _get(self.doc.data, path)
            shown = f"'{written}'" if isinstance(written, str) else f"{v:g}"
            self.report.error("E-value", f"must be {what}, got {shown}", self.doc.mark(path))
            return None
        return v


def _get(data: Any, path: Path_) -> Any:
    for key in path:
        if isinstance(data, dict):
            data = data.get(key)
        elif isinstance(data, list) and isinstance(key, int) and key < len(data):
            data = data[key]
        else:
            return None
    return data


get_path = _get


def pose_si(pose: Any) -> dict[str, list[float]] | None:
    """Convert an already checked pose mapping to SI without reporting (None if it is bad)."""
    if not isinstance(pose, dict):
        return None
    vals = []
    for key, kind in (("xyz", "length"), ("rpy", "angle")):
        items = pose.get(key, [0, 0, 0])
        qs = [parse_quantity(v, kind).value for v in items]
        if any(q is None for q in qs):
            return None
        vals.append([float(q) for q in qs if q is not None])
    return {"xyz": round_vec(vals[0]), "quat": list(canonical(rpy_to_quat(*vals[1])))}


IDENTITY_POSE: dict[str, list[float]] = {"xyz": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0]}


def check_parameters(doc: Document, report: Report) -> None:
    """Every template parameter is a number or a quantity with a known unit, reported where it
    is defined (whether or not anything uses it)."""
    from sctkit.dsl.units import UNITS

    for name, value in (doc.data.get("parameters") or {}).items():
        unit = unit_of(value)
        mark = doc.mark(("parameters", name))
        if unit is None:
            report.error(
                "E-unit",
                f"parameter '{name}': {value!r} is not a quantity",
                mark,
                "write a number with an optional unit, e.g. 5cm",
            )
        elif not is_known_unit(unit):
            known = [u for units in UNITS.values() for u in units]
            report.error(
                "E-unit",
                f"parameter '{name}': unknown unit '{unit}'",
                mark,
                did_you_mean(unit, known) or f"units: {', '.join(known)}",
            )
