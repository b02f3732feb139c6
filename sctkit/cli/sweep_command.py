"""The body of ``sct sweep`` (out of ``main.py``: MuJoCo loads here, not in ``sct validate``)."""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import click

from sctkit.errors import UsageError

FLUSH_EPISODES = 8
"""Rows are written at least every this many episodes ..."""

FLUSH_SECONDS = 20.0
"""... or this many seconds, so an interrupted sweep loses little."""


def split_users(items: tuple[str, ...]) -> list[str]:
    """``default,tremor:push=body,gain=2,sluggish``: a comma starts another user unless what
    follows is a ``key=value`` of the one before (``--user``'s own syntax)."""
    users: list[str] = []
    for item in items:
        for token in (t.strip() for t in item.split(",")):
            if not token:
                continue
            if "=" in token and ":" not in token and users:
                users[-1] += f",{token}"
            else:
                users.append(token)
    return list(dict.fromkeys(users))


def require_variations(lib: Any, world: str) -> None:
    """``--vary`` on a world that declares no ``vary`` ranges would sweep nothing: refused."""
    instances = lib.world(world).get("instances") or {}
    if not any((inst or {}).get("vary") for inst in instances.values()):
        raise UsageError(
            f"--vary: world '{world}' gives no instance a vary range; add "
            "`vary: {x: [-2cm, 2cm], y: [...], yaw: [...]}` to an instance (docs/sweep.md)"
        )


def check_params(library: Path | None, templates: set[str], sets: dict[str, list[str]]) -> None:
    """Every ``--set`` name is a parameter of a template the sweep runs, and every value is a
    quantity of the parameter's kind (its default's unit's kind), read from the templates as
    loaded (the library was checked already)."""
    from sctkit.dsl.diagnostics import did_you_mean
    from sctkit.dsl.library import load_library
    from sctkit.dsl.units import UNITS, parse_quantity, unit_of

    lib, _ = load_library(() if library is None else (library,), context=library)
    declared: dict[str, dict[str, Any]] = {}  # template -> parameter -> default as written
    for name, doc in lib.valid("template").items():
        if name in templates:
            declared[name] = dict(doc.data.get("parameters") or {})
    for name, values in sets.items():
        scope, _, pname = name.rpartition(".")
        owners = {t: p for t, p in declared.items() if (not scope or t == scope) and pname in p}
        if not owners:
            known = sorted({p for ps in declared.values() for p in ps})
            hint = did_you_mean(pname, known) or (
                f"parameters: {', '.join(known)}" if known else "its templates have none"
            )
            where = f"template '{scope}'" if scope else ", ".join(sorted(templates))
            raise UsageError(f"--set {name}: not a parameter of {where}; {hint}")
        for template, params in owners.items():
            unit = unit_of(params[pname]) or ""
            kind = next((k for k, us in UNITS.items() if unit in us), None)
            for v in values:
                if kind is None:  # a plain number: the value is one too
                    ok = unit_of(v) == "" and parse_quantity(v, "ratio").value is not None
                    if not ok:
                        raise UsageError(
                            f"--set {name}={v}: {template}'s {pname} is a plain number "
                            f"({params[pname]}), not '{v}'"
                        )
                    continue
                q = parse_quantity(v, kind)
                if q.value is None:
                    raise UsageError(
                        f"--set {name}={v}: {q.error}; {template}'s {pname} is "
                        f"{params[pname]} ({q.hint or 'a ' + kind})"
                    )


def sweep_command(
    *,
    task: str | None,
    obj: str | None,
    scenario: Path | None,
    world: str,
    seeds: str,
    users: tuple[str, ...],
    sets: tuple[str, ...],
    jobs: int | None,
    vary: bool,
    ray_address: str | None,
    out: Path | None,
    perception: str,
    timeout: float,
    fmt: str,
    library: Path | None,
    runtime_library: Any,
) -> int:
    """Plan (every check before anything runs), run what the table lacks, summarise."""
    try:
        import pyarrow  # noqa: F401 - the table's format
    except ImportError as exc:
        raise UsageError("sct sweep needs pyarrow: pip install 'sctkit[sim]'") from exc
    from sctkit.cli.run_command import _scenario_path
    from sctkit.run.scenario import TaskSpec, load_scenario, plan_tasks
    from sctkit.run.sweep import (
        ResultsTable,
        SweepSpec,
        library_with,
        parse_seeds,
        parse_sets,
        run_local,
        run_ray,
    )
    from sctkit.run.users import user_model
    from sctkit.runtime.world_state import WorldState

    if scenario is not None:
        if task or obj:
            raise UsageError("give either TASK --object NAME or --scenario FILE, not both")
        scenario_path = _scenario_path(scenario)
        name, world, specs = load_scenario(scenario_path, library)
        target = f"scenario {name}"
    else:
        if not task or not obj:
            raise UsageError("sct sweep needs TASK --object NAME, or --scenario FILE")
        specs = [TaskSpec(task, obj)]
        target = f"{task}({obj})"
    seed_list = parse_seeds(seeds)
    user_list = split_users(users) or ["default"]
    for u in user_list:  # as sct run reads --user
        user_model(u)
    set_map = parse_sets(sets)
    if not (timeout > 0 and timeout < 1e6):
        raise UsageError(f"--timeout must be a positive number of seconds, got {timeout}")
    if jobs is not None and jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {jobs}")
    if jobs is not None and ray_address is not None:
        raise UsageError("--jobs is for local processes; with --ray the cluster schedules")
    lib, world_name = runtime_library(world, library)
    if vary:
        require_variations(lib, world_name)
    ws = WorldState.from_world(lib, world_name)
    plan_tasks(lib, ws, specs)  # unknown tasks, objects, reach: before anything runs
    if set_map:
        check_params(library, {s.template for s in specs}, set_map)
    spec = SweepSpec(
        world=world_name,
        tasks=tuple((s.template, s.object) for s in specs),
        target=target,
        users=tuple(user_list),
        seeds=tuple(seed_list),
        sets=tuple((k, tuple(v)) for k, v in set_map.items()),
        perception=perception,
        timeout=timeout,
        library=None if library is None else str(library.resolve()),
        world_files=(str(Path(world).resolve()),) if world.endswith((".yaml", ".yml")) else (),
        vary=vary,
    )
    episodes = spec.episodes()
    for combo in {json.dumps(e["params"], sort_keys=True) for e in episodes}:
        # each value checks, and is compiled once (forked workers inherit the cache)
        library_with(spec.library, json.loads(combo), spec.world_files)
    folder = out or Path("sweep-" + target.replace("scenario ", "").replace("(", "-").rstrip(")"))
    ray = None
    if ray_address is not None:  # before the folder is made: an unreachable cluster leaves none
        from sctkit.run.sweep import connect_ray

        ray = connect_ray(ray_address)
    table = ResultsTable(folder)
    table.open(spec)
    done = table.done()
    todo = [e for e in episodes if e["key"] not in done]
    n_jobs = jobs or len(os.sched_getaffinity(0))
    where = f"Ray at {ray_address}" if ray is not None else f"{n_jobs} process(es)"
    click.echo(
        f"sct sweep: {target}, {len(episodes)} episodes ({len(episodes) - len(todo)} in "
        f"{folder} already), {len(todo)} to run on {where}",
        err=True,
    )
    interrupted = False
    if todo:
        runner = run_ray(todo, ray) if ray is not None else run_local(todo, n_jobs)
        interrupted = _drive(runner, table, len(todo))
    index = {e["key"]: e["episode"] for e in episodes}
    rows = [dict(r, episode=index[r["key"]]) for r in table.rows() if r["key"] in index]
    report = _report(rows, spec, scenario, folder)
    if fmt == "json":
        click.echo(json.dumps({**report, "interrupted": interrupted}, indent=2))
    else:
        click.echo(_text(report))
    if interrupted:
        click.echo(
            f"sct sweep: interrupted; {folder} keeps what was done (run again to go on)", err=True
        )
        return 130
    return 0


def _drive(runner: Any, table: Any, total: int) -> bool:
    """Rows into the table as episodes finish, with a progress bar; True if interrupted."""
    pending: list[dict[str, Any]] = []
    last_flush = time.monotonic()
    ok = n = 0
    t0 = time.monotonic()
    tty = sys.stderr.isatty()
    interrupted = False

    def line() -> str:
        rate = f"{ok}/{n} tasks ok ({100 * ok / n:.0f} %)" if n else "no task yet"
        return rate

    bar: Any
    with click.progressbar(
        length=total,
        label="sct sweep",
        file=sys.stderr,
        show_eta=True,
        show_pos=True,
        item_show_func=lambda _: line(),
    ) as bar:
        episodes_done = 0
        try:
            for rows in runner:
                pending.extend(rows)
                episodes_done += 1
                n += len(rows)
                ok += sum(r["outcome"] in ("ok", "done") for r in rows)
                bar.update(1, rows)
                if not tty and (episodes_done % max(1, total // 20) == 0 or episodes_done == total):
                    elapsed = time.monotonic() - t0
                    eta = elapsed / episodes_done * (total - episodes_done)
                    click.echo(
                        f"sct sweep: {episodes_done}/{total} episodes, {line()}, ETA {eta:.0f} s",
                        err=True,
                    )
                flushed = len(pending) and (
                    episodes_done % FLUSH_EPISODES == 0
                    or time.monotonic() - last_flush > FLUSH_SECONDS
                )
                if flushed:
                    table.append(pending)
                    pending, last_flush = [], time.monotonic()
        except KeyboardInterrupt:
            interrupted = True
        finally:
            close = getattr(runner, "close", None)
            if close is not None:
                close()  # stops the workers (their running episodes are dropped)
            table.append(pending)
    return interrupted


def _report(
    rows: list[dict[str, Any]], spec: Any, scenario: Path | None, folder: Path
) -> dict[str, Any]:
    from sctkit.run.sweep import failure_groups, rates, reproduce_command

    groups = failure_groups(rows)
    return {
        "target": spec.target,
        "world": spec.world,
        "results": str(folder),
        "episodes": len({r["key"] for r in rows}),
        "rows": len(rows),
        "rates": rates(rows),
        "failures": [
            {
                **{k: g[k] for k in ("task", "outcome", "reason", "count", "example", "users")},
                "seed": g["reproduce"]["seed"],
                "reproduce": reproduce_command(
                    g["reproduce"], None if scenario is None else str(scenario), spec.timeout
                ),
            }
            for g in groups
        ],
        "wall_s": round(sum({r["key"]: r["wall_s"] for r in rows}.values()), 1),
        "simulated_s": round(sum({r["key"]: r["simulated_s"] for r in rows}.values()), 1),
    }


def _text(report: dict[str, Any]) -> str:
    lines = [f"{report['target']} in {report['world']}: {report['episodes']} episodes"]
    shown_params = any(r["params"] for r in report["rates"])
    head = f"{'task':<30} {'user':<22} " + (f"{'parameters':<24} " if shown_params else "")
    lines.append(head + f"{'ok':>9} {'rate':>6}  95 % interval")
    for r in report["rates"]:
        params = ", ".join(f"{k}={v}" for k, v in sorted(r["params"].items()))
        lines.append(
            f"{r['task']:<30} {r['user']:<22} "
            + (f"{params:<24} " if shown_params else "")
            + f"{r['successes']:>4}/{r['n']:<4} {100 * r['rate']:5.1f}%  "
            f"[{100 * r['low']:.1f}, {100 * r['high']:.1f}] %"
        )
    if report["failures"]:
        lines.append("failures by reason:")
        for g in report["failures"]:
            users = ", ".join(f"{u} {c}" for u, c in g["users"].items())
            lines.append(f"  {g['count']:>4} x {g['task']} ({g['outcome']}): {g['example']}")
            lines.append(f"         users: {users}; reproduce: {g['reproduce']}")
    else:
        lines.append("no failures")
    sim_s, wall_s = report["simulated_s"], report["wall_s"]
    if wall_s > 0 and math.isfinite(sim_s):
        lines.append(
            f"{sim_s:.0f} s simulated in {wall_s:.0f} s of episode wall time; "
            f"results: {report['results']}"
        )
    return "\n".join(lines)
