"""The spec's kitchen (``scenarios/kitchen.yaml``: pick the bottle, pour, put it back, pick
the mug, drink, put it back, open and close the drawer, open the fridge, open the door and
drive through) in one ``sct run`` per seed, on ten seeds, as issue 5 asks: every task succeeds
on at least 9 of the 10, and a run exits non-zero exactly when one of its tasks failed.

The wider sweep is ``sct bench --only seed_sweep``; on 2026-12-21 the kitchen passed 797 of
800 tasks on seeds 0-79 (the issue note has the failures)."""

from __future__ import annotations

import json
from collections import Counter

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.dsl.library import bundled_root
from sctkit.run.scenario import load_scenario

SEEDS = range(10)


@pytest.mark.slow
def test_every_kitchen_task_succeeds_on_nine_of_ten_seeds() -> None:
    _, _, specs = load_scenario(bundled_root() / "scenarios" / "kitchen.yaml")
    wins: Counter[str] = Counter()
    failures = []
    for seed in SEEDS:
        result = CliRunner().invoke(
            cli,
            # the control's check on the simulator's truth (issue 5); on the perceived world
            # it is sct bench --only perceived_sweep (4x slower: a benchmark, not a test)
            [
                *("run", "--scenario", "kitchen", "--seed", str(seed), "--format", "json"),
                *("--perception", "truth"),
            ],
            catch_exceptions=False,
        )
        results = json.loads(result.stdout)["results"]
        assert len(results) == len(specs) == 10, result.stderr
        failed = [r for r in results if not r["success"]]
        assert result.exit_code == (1 if failed else 0), (seed, result.exit_code, failed)
        failures += [(seed, r["task"], r["reason"]) for r in failed]
        wins.update(r["task"] for r in results if r["success"])
    tasks = [f"{s.template}({s.object})" for s in specs]
    assert all(wins[t] >= 9 for t in tasks), (wins, failures)
