"""03 — Compile, add an object without touching any template, and plan.

Adds ``blue_cup`` (class ``_mug``) next to the bundled library: it gets pick, place, release
and drink_from_mug with no template edited (polymorphism). Then compiles the state machines
and the PDDL domain, writes the kitchen problem, and has a planner (pyperplan through
unified-planning) find the tasks that reach the kitchen's goal.

Run: ``python examples/03_compile_and_plan.py``
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import sctkit
from sctkit.compile.artefacts import domain_spec, problem_spec
from sctkit.compile.pddl import solve

BLUE_CUP = """\
object: blue_cup
class: _mug
attributes: {color: blue, radius: 0.035, height: 0.09}
"""


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        cup = Path(tmp) / "blue_cup.yaml"
        cup.write_text(BLUE_CUP, encoding="utf-8")
        result = sctkit.check([cup])
        if not result.ok:
            raise SystemExit("\n".join(d.format() for d in result.report.errors))
        rl = result.resolved
        print("blue_cup gets:", ", ".join(rl.objects["blue_cup"].task_names))

        files = sctkit.compile_library(rl, worlds=["kitchen"])
        out = Path(tmp) / "build"
        sctkit.write_artefacts(files, out)
        fsm = json.loads((out / "fsm" / "drink_from_mug" / "blue_cup.json").read_text())
        print(
            f"compiled {sum(k.startswith('fsm/') for k in files)} state machines; "
            f"drink_from_mug for blue_cup starts in '{fsm['start']}' with states "
            f"{', '.join(fsm['states'])}"
        )

    plan = solve(domain_spec(rl), problem_spec(rl, "kitchen"))
    print(f"kitchen plan ({len(plan.actions)} tasks, valid: {plan.valid}):")
    for i, (action, args) in enumerate(plan.actions, 1):
        print(f"  {i}. {action}({', '.join(args)})")


if __name__ == "__main__":
    main()
