"""The bodies of ``sct emg synth|train|eval`` (kept out of ``main.py`` so that ``sct validate``
never imports scipy or scikit-learn)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import click

from sctkit.errors import UsageError

KINDS = ("training", "free")
"""What ``sct emg synth`` records."""


def _fmt(v: float, pct: bool = False) -> str:
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return f"{100 * v:.2f} %" if pct else f"{v:.3f}"


def _json(v: Any) -> Any:
    """NaN (no samples of that kind) as null."""
    if isinstance(v, float):
        return None if math.isnan(v) else round(v, 4)
    if isinstance(v, dict):
        return {k: _json(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_json(x) for x in v]
    return v


def _evaluation_json(e: Any) -> dict[str, Any]:
    return {
        "samples": e.samples,
        "r2": {"x": e.r2[0], "y": e.r2[1], "z": e.r2[2]},
        "direction_accuracy": e.direction_accuracy,
        "rest_samples": e.rest_samples,
        "false_activation_rate": e.false_activation_rate,
        "trigger": {
            "impulses": e.trigger_impulses,
            "precision": e.trigger_precision,
            "recall": e.trigger_recall,
            "sample_precision": e.trigger_sample_precision,
            "sample_recall": e.trigger_sample_recall,
        },
    }


def _evaluation_text(e: Any, indent: str = "  ") -> list[str]:
    r2 = "  ".join(f"{a} {_fmt(v)}" for a, v in zip("xyz", e.r2, strict=True))
    lines = [
        f"{indent}R²                         {r2}",
        f"{indent}direction accuracy         {_fmt(e.direction_accuracy, True)}",
        f"{indent}false activations at rest  {_fmt(e.false_activation_rate, True)} of "
        f"{e.rest_samples} samples",
        f"{indent}trigger                    precision {_fmt(e.trigger_precision)}  recall "
        f"{_fmt(e.trigger_recall)} ({e.trigger_impulses} impulses; per sample "
        f"{_fmt(e.trigger_sample_precision)} / {_fmt(e.trigger_sample_recall)})",
    ]
    return lines if e.trigger_impulses else lines[:-1]


def synth_command(
    output: Path, kind: str, person: int, seed: int, channels: int, duration: float
) -> None:
    """Write a synthetic session file."""
    from sctkit.emg.session import write_session
    from sctkit.emg.signals import Person, free_session, training_session

    if not 1 <= channels <= 8:
        raise UsageError(f"--channels {channels}: 1 to 8 sensors")
    for name, value in (("--person", person), ("--seed", seed)):
        if value < 0:
            raise UsageError(f"{name} {value}: seeds are integers >= 0")
    if not (math.isfinite(duration) and 1.0 <= duration <= 3600.0):
        raise UsageError(f"--duration {duration}: 1 to 3600 s")
    who = Person.synthetic(channels, person)
    if kind == "training":
        s = training_session(who, seed)
    else:
        s = free_session(who, seed, duration=duration)
    s.meta["person"] = str(person)
    try:
        write_session(s, output)
    except OSError as exc:
        raise UsageError(f"cannot write {output}: {exc.strerror or exc}") from exc
    click.echo(
        f"wrote {output}: {kind} session of person {person}, {s.n_channels} channels, "
        f"{len(s) / 1000:.1f} s",
        err=True,
    )


def _read(path: Path) -> Any:
    from sctkit.emg.session import read_session

    return read_session(path)


def train_command(session: Path, output: Path | None, fmt: str) -> None:
    """Train a decoder on a session; report it and its figures on the held-out cycle 1."""
    from sctkit.emg.metrics import evaluate
    from sctkit.emg.session import PARTS
    from sctkit.emg.training import train

    s = _read(session)
    result = train(s)
    for w in result.warnings:
        click.echo(w, err=True)
    dec = result.decoder
    held_out = evaluate(dec, s, ("cycle1",)) if (s.part == PARTS["cycle1"]).any() else None
    trig = evaluate(dec, s, ("trigger",))
    if output is not None:
        try:
            dec.save(output)
        except OSError as exc:
            raise UsageError(f"cannot write {output}: {exc.strerror or exc}") from exc
    report = {
        "session": str(session),
        "channels": list(dec.channels),
        "threshold": dec.threshold,
        "threshold_binary_search": result.threshold_star,
        "samples": result.samples,
        "gp": {
            "approximation": "subset of data",
            "points": int(dec.inducing.shape[0]),
            "length_scale": dict(zip("xyz", map(float, dec.length_scale), strict=True)),
            "noise_variance": dict(zip("xyz", map(float, dec.noise), strict=True)),
        },
        "held_out_cycle1": _evaluation_json(held_out) if held_out else None,
        "trigger_set": _evaluation_json(trig)["trigger"],
        "decoder": str(output) if output else None,
        "warnings": result.warnings,
    }
    if fmt == "json":
        click.echo(json.dumps(_json(report), indent=2))
        return
    n = result.samples
    dirs = sum(v for k, v in n.items() if k not in ("rest", "trigger"))
    click.echo(
        f"trained on {session}: {dec.n_channels} channels, cycles 2-4: {dirs} direction, "
        f"{n['rest']} rest and {n['trigger']} trigger samples"
    )
    click.echo(
        f"activity threshold {dec.threshold:.3g} (binary search {result.threshold_star:.3g}, "
        "times margin 1.5)"
    )
    ls = "  ".join(f"{a} ℓ={v:.3g}" for a, v in zip("xyz", dec.length_scale, strict=True))
    click.echo(f"GPs on a subset of {dec.inducing.shape[0]} points: {ls}")
    if held_out is not None:
        click.echo("held-out cycle 1 (not used for training):")
        for line in _evaluation_text(held_out):
            click.echo(line)
    click.echo(
        f"trigger set: precision {_fmt(trig.trigger_precision)}  recall "
        f"{_fmt(trig.trigger_recall)} ({trig.trigger_impulses} impulses)"
    )
    if output is not None:
        click.echo(f"wrote {output}", err=True)


def eval_command(decoder: Path, session: Path, fmt: str) -> None:
    """Evaluate a decoder (a file of ``sct emg train -o``, or a session to train on first)
    on a session."""
    from sctkit.emg.decoder import Decoder
    from sctkit.emg.metrics import evaluate
    from sctkit.emg.training import train

    if decoder.suffix.lower() == ".csv":
        result = train(_read(decoder))
        for w in result.warnings:
            click.echo(w, err=True)
        dec = result.decoder
    else:
        if not decoder.is_file():
            raise UsageError(f"{decoder}: no such decoder file (sct emg train -o writes one)")
        dec = Decoder.load(decoder)
    s = _read(session)
    if s.n_channels != dec.n_channels or s.channels != dec.channels:
        missing = [c for c in dec.channels if c not in s.channels]
        extra = [c for c in s.channels if c not in dec.channels]
        why = "; ".join(
            [f"missing {', '.join(missing)}"] * bool(missing)
            + [f"not in the decoder: {', '.join(extra)}"] * bool(extra)
        )
        raise UsageError(
            f"{session}: channels {', '.join(s.channels)} do not match the decoder's "
            f"{', '.join(dec.channels)}" + (f" ({why})" if why else " (another order)")
        )
    from sctkit.emg.features import WINDOW

    if len(s) <= WINDOW:
        raise UsageError(
            f"{session}: {len(s)} samples; evaluating needs more than one feature window "
            f"({WINDOW} samples at 1 kHz)"
        )
    from sctkit.emg.session import check_signals

    for w in check_signals(s):
        click.echo(w, err=True)
    e = evaluate(dec, s)
    if fmt == "json":
        out = {"decoder": str(decoder), "session": str(session), **_evaluation_json(e)}
        click.echo(json.dumps(_json(out), indent=2))
        return
    click.echo(f"decoder {decoder} on {session} ({e.samples} samples):")
    for line in _evaluation_text(e):
        click.echo(line)
