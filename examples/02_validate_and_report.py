"""02 — Validate a template and print its errors.

Writes a small template with three typos, that no class lists yet, to a temporary folder,
checks it against the bundled library (a loose file is checked in the bundled context) and
prints the problems both as compiler-style lines and as JSON, the two reporters that
``sct validate`` offers.

Run: ``python examples/02_validate_and_report.py``
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import sctkit
from sctkit.dsl.reporting import json_report, text_report

TEMPLATE = """\
template: nudge
applies_to: _mug
arguments: {hand: _hand}
pddl:
  precondition: [grasped object hand]
start: move
end: done
states:
  move:
    input_mappings:
      - {type: linear, frame: base, axes: {x: tx, y: ty}, gain: {translation: 5cm/s}}
    active_constraints:
      - {type: cone, frame: object.grasp_sid, axis: z, half_angle: 25deg}   # typo
    transitions:
      - {to: done, when: {sensor: {name: tof, below: 3furlong}}}           # unknown unit
      - {to: dnoe, when: {trigger: true}}                                  # unknown state
  done: {}
"""


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "nudge.yaml"
        path.write_text(TEMPLATE, encoding="utf-8")
        result = sctkit.check([path])
        print(f"{len(result.report.errors)} errors:")
        print(text_report(result.report), end="")
        print("\nthe same as JSON (first entry):")
        print(json_report(result.report).split("},")[0] + "}")


if __name__ == "__main__":
    main()
