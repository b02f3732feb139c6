"""``sct sweep``: a template's robustness over seeds, users and parameter values.

A sweep is the product of its settings: every user × every combination of the ``--set``
values × every seed is one **episode**, a pure function of its settings (:func:`run_episode`
builds a fresh simulation from them; nothing else reaches it), so it gives the same rows in
this process, in a worker process and on a Ray worker. An episode runs one task, or a
scenario's tasks in order, and gives one row per task.

The rows stream into a folder that is one Parquet table (pyarrow reads the folder as a
dataset): ``sweep.json`` says which sctkit and which table format wrote it, and each batch of
rows is a ``part-NNNNNN.parquet`` written atomically, so a sweep stopped at any point (Ctrl-C,
a crash) keeps what was done, and running it again skips the episodes already in the table.

Parameter values (``--set align_distance=4cm,5cm``) replace the template's ``parameters``
before the library is checked and compiled, as if the file said so; a value of the wrong
kind (``4kg`` for a length) is refused before anything runs.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
import math
import os
import re
import time
from collections import Counter, defaultdict
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sctkit.errors import UsageError

__all__ = [
    "FORMAT",
    "ResultsTable",
    "SweepSpec",
    "failure_groups",
    "parse_seeds",
    "parse_sets",
    "rates",
    "run_episode",
    "wilson",
]

FORMAT = 1
"""The version of the table's columns and files; a folder of another is refused."""

COLUMNS: tuple[tuple[str, str], ...] = (
    ("episode", "int64"),
    ("task_index", "int64"),
    ("key", "string"),
    ("target", "string"),
    ("world", "string"),
    ("user", "string"),
    ("seed", "int64"),
    ("params", "string"),
    ("perception", "string"),
    ("vary", "bool"),
    ("task", "string"),
    ("outcome", "string"),
    ("reason", "string"),
    ("duration_s", "float64"),
    ("path_m", "float64"),
    ("effort_s", "float64"),
    ("max_residual", "float64"),
    ("max_penetration_m", "float64"),
    ("person_contacts", "int64"),
    ("person_penetration_m", "float64"),
    ("person_where", "string"),
    ("simulated_s", "float64"),
    ("wall_s", "float64"),
)
"""One row per task of an episode: its settings (``params`` as JSON), what happened, and the
episode's simulated and wall time. ``outcome`` is ``ok``, ``failed``, ``done`` (no success
criterion declared) or ``error`` (the episode raised; ``reason`` says what)."""

NOT_COMPARED = frozenset({"wall_s"})
"""Columns that differ between runs of the same episode (everything else is its result)."""


# -- settings ----------------------------------------------------------------------------------


def parse_seeds(text: str) -> list[int]:
    """``0-99``, ``7`` or ``0-4,10,20-22``: the seeds, in order, without repeats."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if m is None:
            raise UsageError(
                f"--seeds {text}: '{part}' is not a seed or a range; write e.g. 0-99 or 0,3,5-7"
            )
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if hi < lo:
            raise UsageError(f"--seeds {text}: the range {part} runs backwards; write {hi}-{lo}")
        if hi - lo > 1_000_000:
            raise UsageError(f"--seeds {text}: {hi - lo + 1} seeds is more than a sweep holds")
        seeds.extend(s for s in range(lo, hi + 1) if s not in seeds)
    return seeds


def parse_sets(items: Sequence[str]) -> dict[str, list[str]]:
    """``--set name=v1,v2`` (repeatable): parameter -> its values, as written."""
    out: dict[str, list[str]] = {}
    for item in items:
        name, eq, values = item.partition("=")
        name = name.strip()
        if not eq or not name or not values.strip():
            raise UsageError(f"--set {item}: write NAME=VALUE[,VALUE...], e.g. align_distance=4cm")
        if name in out:
            raise UsageError(f"--set {name} is given twice; list its values once: {name}=a,b")
        vals = [v.strip() for v in values.split(",")]
        if any(not v for v in vals):
            raise UsageError(f"--set {item}: an empty value")
        out[name] = vals
    return out


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep runs: the target (one task, or a scenario), and the settings it varies."""

    world: str
    tasks: tuple[tuple[str, str], ...]
    """``(template, object)`` of each task an episode runs, in order."""
    target: str
    """``pick(red_mug)``, or ``scenario kitchen``."""
    users: tuple[str, ...]
    seeds: tuple[int, ...]
    sets: tuple[tuple[str, tuple[str, ...]], ...] = ()
    """Parameter -> the values it takes (their product is swept)."""
    perception: str = "truth"
    timeout: float = 60.0
    library: str | None = None
    world_files: tuple[str, ...] = ()
    """World files to read besides the library (``--world FILE``)."""
    vary: bool = False
    """Each episode moves the world's instances within their ``vary`` ranges (by its seed)."""

    def episodes(self) -> list[dict[str, Any]]:
        """Every episode's settings (JSON-ready), users outermost, then parameter values."""
        names = [n for n, _ in self.sets]
        combos = list(itertools.product(*(v for _, v in self.sets))) or [()]
        out: list[dict[str, Any]] = []
        for user, combo, seed in itertools.product(self.users, combos, self.seeds):
            params = dict(zip(names, combo, strict=True))
            settings = {
                "world": self.world,
                "tasks": [list(t) for t in self.tasks],
                "target": self.target,
                "user": user,
                "seed": seed,
                "params": params,
                "perception": self.perception,
                "timeout": self.timeout,
                "library": self.library,
                "world_files": list(self.world_files),
                "vary": self.vary,
            }
            out.append({**settings, "episode": len(out), "key": episode_key(settings)})
        return out


def episode_key(settings: Mapping[str, Any]) -> str:
    """What identifies an episode's result (its settings, not its place in a sweep)."""
    keep = ("world", "tasks", "user", "seed", "params", "perception", "timeout", "library")
    key = {k: settings[k] for k in keep}
    if settings.get("world_files"):
        key["world_files"] = settings["world_files"]
    if settings.get("vary"):
        key["vary"] = True
    return json.dumps(key, sort_keys=True, separators=(",", ":"))


# -- one episode -------------------------------------------------------------------------------

_LIBS: dict[tuple[str | None, str], Any] = {}
"""Runtime libraries compiled in this process, by library and parameter values."""


def library_with(
    library: str | None, params: Mapping[str, str], world_files: Sequence[str] = ()
) -> Any:
    """The runtime library with the template parameters ``params`` replaced (``name`` in every
    template that has it, ``template.name`` in one), checked and compiled; cached.

    Raises:
        DslError: If a value does not check (its unit, its range), at the template's line.
    """
    from sctkit.runtime.library import RuntimeLibrary

    cache_key = (library, json.dumps([dict(params), list(world_files)], sort_keys=True))
    found = _LIBS.get(cache_key)
    if found is not None:
        return found
    if library is None and not params and not world_files:
        out = RuntimeLibrary.bundled()
    else:
        from sctkit.dsl.check import check_loaded
        from sctkit.dsl.library import load_library
        from sctkit.errors import DslError

        root = None if library is None else Path(library)
        paths = (*(() if root is None else (root,)), *(Path(w) for w in world_files))
        lib, report = load_library(paths, context=root)
        templates = lib.definitions["template"]
        for tname, doc in list(templates.items()):
            mine = {
                p: v
                for name, v in params.items()
                for scope, _, p in [name.rpartition(".")]
                if scope in ("", tname) and p in (doc.data.get("parameters") or {})
            }
            if mine:  # the loader's documents are shared (cached by content): change a copy
                data = copy.deepcopy(doc.data)
                data["parameters"].update(mine)
                new = dataclasses.replace(doc, data=data)
                templates[tname] = new
                lib.files = [new if d is doc else d for d in lib.files]
        result = check_loaded(lib, report)
        if result.report.errors:
            raise DslError(result.report.errors)
        out = RuntimeLibrary.from_resolved(result.resolved)
    _LIBS[cache_key] = out
    return out


def run_episode(settings: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One episode (:meth:`SweepSpec.episodes`'s settings): its rows, one per task. Never
    raises for what the episode does: an exception is the row ``error`` with its one-line
    summary."""
    t0 = time.perf_counter()
    base = {
        "episode": int(settings["episode"]),
        "key": str(settings["key"]),
        "target": str(settings["target"]),
        "world": str(settings["world"]),
        "user": str(settings["user"]),
        "seed": int(settings["seed"]),
        "params": json.dumps(settings["params"], sort_keys=True),
        "perception": str(settings["perception"]),
        "vary": bool(settings.get("vary", False)),
    }
    try:
        return _episode_rows(settings, base, t0)
    except Exception as exc:  # an episode's crash is a result, and the sweep goes on
        message = " ".join(str(exc).split()) or "(no message)"
        return [
            {
                **base,
                **_EMPTY,
                "task_index": 0,
                "task": " ".join(f"{t}({o})" for t, o in settings["tasks"]),
                "outcome": "error",
                "reason": f"{type(exc).__name__}: {message}"[:500],
                "wall_s": time.perf_counter() - t0,
            }
        ]


_EMPTY = {
    "duration_s": math.nan,
    "path_m": math.nan,
    "effort_s": math.nan,
    "max_residual": math.nan,
    "max_penetration_m": math.nan,
    "person_contacts": 0,
    "person_penetration_m": math.nan,
    "person_where": "",
    "simulated_s": 0.0,
}


def _episode_rows(
    settings: Mapping[str, Any], base: dict[str, Any], t0: float
) -> list[dict[str, Any]]:
    from sctkit.run.scenario import TaskSpec, run_tasks
    from sctkit.run.simulation import Simulation
    from sctkit.run.users import decoder, tablet_wrap, user_model
    from sctkit.runtime.world_state import WorldState

    lib = library_with(settings["library"], settings["params"], settings.get("world_files", ()))
    seed = int(settings["seed"])
    world = WorldState.from_world(
        lib, settings["world"], vary=seed if settings.get("vary") else None
    )
    sim = Simulation(lib, world)
    if settings["perception"] == "sim":
        from sctkit.run.perceived import PerceivedWorld

        sim.perceived = PerceivedWorld(sim, seed=seed)
    specs = [TaskSpec(t, o) for t, o in settings["tasks"]]
    kind, model = user_model(str(settings["user"]))
    sim, results = run_tasks(
        lib,
        world,
        specs,
        model=model,
        seed=seed,
        timeout=float(settings["timeout"]),
        sim=sim,
        interface=decoder(kind, seed),
        wrap=tablet_wrap(sim) if kind == "tablet" else None,
    )
    wall = time.perf_counter() - t0
    rows = []
    for i, r in enumerate(results):
        row = r.row()
        where = row.get("person_where") or ""
        rows.append(
            {
                **base,
                "task_index": i,
                **{k: row[k] for k in ("task", "outcome", "reason")},
                **{
                    k: float(row[k])
                    for k in (
                        "duration_s",
                        "path_m",
                        "effort_s",
                        "max_residual",
                        "max_penetration_m",
                        "person_penetration_m",
                    )
                },
                "person_contacts": int(row["person_contacts"]),
                "person_where": ", ".join(where) if isinstance(where, list) else str(where),
                "simulated_s": float(sim.time),
                "wall_s": wall,
            }
        )
    return rows


# -- the table ---------------------------------------------------------------------------------


@dataclass
class ResultsTable:
    """The sweep's folder: ``sweep.json`` and the Parquet parts of its rows."""

    folder: Path
    _next: int = field(default=0, init=False)

    META = "sweep.json"

    def open(self, spec: SweepSpec) -> None:
        """Create the folder, or check that this sctkit can add to it.

        Raises:
            UsageError: If it holds a table of another format or another version, or other
                files than a sweep's (nothing is changed then).
        """
        from sctkit import __version__

        meta_path = self.folder / self.META
        if meta_path.exists():
            try:
                meta = json.loads(meta_path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise UsageError(f"{meta_path}: not a sweep's description ({exc})") from exc
            fmt, version = meta.get("format"), meta.get("sctkit")
            if fmt != FORMAT or version != __version__:
                raise UsageError(
                    f"{self.folder}: written by sctkit {version} (table format {fmt}); this is "
                    f"sctkit {__version__} (format {FORMAT}), whose rows would not compare: "
                    "give another --out (nothing was changed)"
                )
            if meta.get("world") != spec.world or meta.get("target") != spec.target:
                raise UsageError(
                    f"{self.folder}: holds a sweep of {meta.get('target')} in "
                    f"{meta.get('world')}, not of {spec.target} in {spec.world}: give another "
                    "--out (nothing was changed)"
                )
        else:
            if self.folder.exists() and any(self.folder.iterdir()):
                raise UsageError(
                    f"{self.folder}: a folder with other files, not a sweep's; give a new or "
                    "empty folder to --out"
                )
            try:
                self.folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise UsageError(f"--out {self.folder}: {exc.strerror or exc}") from exc
            _atomic_write(
                meta_path,
                json.dumps(
                    {
                        "format": FORMAT,
                        "sctkit": __version__,
                        "world": spec.world,
                        "target": spec.target,
                    },
                    indent=2,
                ).encode(),
            )
        self._next = 1 + max((int(p.stem.split("-")[1]) for p in self._parts()), default=0)

    def _parts(self) -> list[Path]:
        return sorted(self.folder.glob("part-*.parquet"))

    def append(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Write ``rows`` as the next part (atomically: a part is there whole, or not)."""
        if not rows:
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist([dict(r) for r in rows], schema=_schema())
        path = self.folder / f"part-{self._next:06d}.parquet"
        tmp = path.with_name(f".{path.name}.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        self._next += 1

    def rows(self) -> list[dict[str, Any]]:
        """Every row written so far, ordered by episode and task."""
        import pyarrow.parquet as pq

        out: list[dict[str, Any]] = []
        for part in self._parts():
            table = pq.read_table(part)
            meta = table.schema.metadata or {}
            if meta.get(b"sctkit_sweep_format") != str(FORMAT).encode():
                raise UsageError(f"{part}: not a part of a format-{FORMAT} sweep table")
            out.extend(table.to_pylist())
        return sorted(out, key=lambda r: (r["episode"], r["task_index"]))

    def done(self) -> set[str]:
        """The keys of the episodes in the table."""
        return {r["key"] for r in self.rows()}


def _schema() -> Any:
    import pyarrow as pa

    types = {
        "int64": pa.int64(),
        "float64": pa.float64(),
        "string": pa.string(),
        "bool": pa.bool_(),
    }
    return pa.schema(
        [(n, types[t]) for n, t in COLUMNS], metadata={"sctkit_sweep_format": str(FORMAT)}
    )


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


# -- running -----------------------------------------------------------------------------------


def _quiet_worker() -> None:
    """Workers leave Ctrl-C to the sweep (which stops them)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_local(episodes: Sequence[Mapping[str, Any]], jobs: int) -> Iterator[list[dict[str, Any]]]:
    """Each episode's rows as it finishes, on ``jobs`` processes (1: in this one)."""
    if jobs <= 1:
        for ep in episodes:
            yield run_episode(ep)
        return
    import multiprocessing

    pool = multiprocessing.get_context("fork").Pool(jobs, initializer=_quiet_worker)
    try:
        yield from pool.imap_unordered(run_episode, episodes, chunksize=1)
        pool.close()
    finally:
        pool.terminate()  # Ctrl-C or a consumer that stopped: the running episodes go
        pool.join()


RAY_TIMEOUT = 30.0
"""Seconds to reach a Ray cluster before giving up with a clear line."""


def connect_ray(address: str) -> Any:
    """``ray.init`` on ``address`` (``auto``: the cluster on this machine, or RAY_ADDRESS),
    refused in one line within :data:`RAY_TIMEOUT` s when it cannot be reached.

    Raises:
        UsageError: If Ray is not installed or the cluster does not answer.
    """
    try:
        import ray
    except ImportError as exc:
        raise UsageError("--ray needs Ray: pip install 'sctkit[ray]'") from exc
    host, _, port = address.rpartition(":")
    if address != "auto" and not address.startswith("ray://"):
        import socket

        if not host or not port.isdigit():
            raise UsageError(f"--ray {address}: not an address; give HOST:PORT or auto")
        try:  # ray.init itself retries an unreachable head for minutes
            socket.create_connection((host, int(port)), timeout=min(10.0, RAY_TIMEOUT)).close()
        except OSError as exc:
            raise UsageError(
                f"--ray {address}: no Ray cluster answers there ({exc.strerror or exc}); "
                "start one with `ray start --head` or check the address"
            ) from exc
    import threading

    outcome: dict[str, Any] = {}

    def init() -> None:
        try:
            outcome["ctx"] = ray.init(
                address=address, ignore_reinit_error=True, log_to_driver=False
            )
        except Exception as exc:  # reported in the one line below
            outcome["error"] = exc

    thread = threading.Thread(target=init, daemon=True)
    thread.start()
    thread.join(RAY_TIMEOUT)
    if thread.is_alive() or "error" in outcome:
        why = outcome.get("error") or f"no answer in {RAY_TIMEOUT:.0f} s"
        first = str(why).strip().splitlines()[0] if str(why).strip() else type(why).__name__
        raise UsageError(f"--ray {address}: cannot connect to a Ray cluster: {first}")
    return ray


def run_ray(episodes: Sequence[Mapping[str, Any]], ray: Any) -> Iterator[list[dict[str, Any]]]:
    """Each episode's rows as it finishes, one Ray task per episode (one CPU each)."""
    remote = ray.remote(num_cpus=1, max_retries=0)(run_episode)
    pending = [remote.remote(dict(ep)) for ep in episodes]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)


# -- the summary -------------------------------------------------------------------------------


def wilson(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a success rate (scipy's)."""
    if n == 0:
        return (0.0, 1.0)
    from scipy.stats import binomtest

    ci = binomtest(successes, n).proportion_ci(confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def _counts(row: Mapping[str, Any]) -> bool:
    """Whether a row is a success (``done`` counts as one: no criterion to miss)."""
    return row["outcome"] in ("ok", "done")


def rates(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Success per task × user × parameter values: n, successes, rate, Wilson 95 %."""
    groups: dict[tuple[str, str, str], list[bool]] = defaultdict(list)
    for r in rows:
        groups[(r["task"], r["user"], r["params"])].append(bool(_counts(r)))
    out = []
    for (task, user, params), oks in sorted(groups.items()):
        k, n = sum(oks), len(oks)
        lo, hi = wilson(k, n)
        out.append(
            {
                "task": task,
                "user": user,
                "params": json.loads(params),
                "n": n,
                "successes": k,
                "rate": k / n,
                "low": lo,
                "high": hi,
            }
        )
    return out


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def reason_shape(reason: str) -> str:
    """A failure's reason with its numbers as ``#`` (``open 52°, needs >= 60°`` groups with
    ``open 48°, needs >= 60°``)."""
    return _NUMBER.sub("#", reason)


def failure_groups(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The failures (and errors) by task and reason's shape, the most frequent first; each with
    its count, an example reason and the first episode to reproduce it."""
    groups: dict[tuple[str, str, str], list[Mapping[str, Any]]] = defaultdict(list)
    for r in rows:
        if not _counts(r):
            groups[(r["task"], r["outcome"], reason_shape(r["reason"]))].append(r)
    out = []
    for (task, outcome, shape), members in groups.items():
        first = min(members, key=lambda r: (r["episode"], r["task_index"]))
        out.append(
            {
                "task": task,
                "outcome": outcome,
                "reason": shape,
                "count": len(members),
                "example": first["reason"],
                "users": dict(Counter(r["user"] for r in members)),
                "reproduce": first,
            }
        )
    return sorted(out, key=lambda g: (-g["count"], g["task"], g["reason"]))


def reproduce_command(row: Mapping[str, Any], scenario: str | None, timeout: float) -> str:
    """The ``sct run`` that replays a row's episode, recording it."""
    if scenario is not None:
        what = f"--scenario {scenario}"
    else:
        template, obj = row["target"].rstrip(")").split("(", 1)
        what = f"{template} --object {obj}"
    params = json.loads(row["params"])
    sets = "".join(f" --set {k}={v}" for k, v in sorted(params.items()))
    world = "" if scenario is not None else f" --world {row['world']}"
    user = row["user"]
    return (
        f"sct run {what}{world} --user {user} --seed {row['seed']}"
        f" --perception {row['perception']} --timeout {timeout:g}{sets}"
        + (" --vary" if row.get("vary") else "")
        + f" --record repro-{row['episode']}"
    )
