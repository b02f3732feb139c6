"""The built wheel works on its own: installed into a fresh venv, run outside the checkout.

The module builds the wheel once, installs it (and its dependencies, from the package index)
into a new virtual environment, and runs the installed ``sct`` in a temporary folder that is
not the checkout, with no PYTHONPATH: so the bundled library must come from the wheel
(``sctkit/_library``, the force-include of pyproject.toml), not from the source tree.

The wheel is built with build isolation (``python -m build --wheel``): the backend (hatchling)
is fetched from the package index into a throw-away environment, exactly as a user's or CI's
build does; that takes ~10 s here, so ``--no-isolation`` is not needed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
LIBRARY_FOLDERS = ("schemas", "templates", "object_db", "domains", "robot", "worlds")


def _clean_env() -> dict[str, str]:
    """The environment without anything that would put the checkout (or this venv) on sys.path."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in {"PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "VIRTUAL_ENV", "PYTHONSAFEPATH"}
    }
    env["PYTHONNOUSERSITE"] = "1"  # nor packages of the user site
    return env


def _run(cmd: Sequence[str | Path], cwd: Path, timeout: float) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(c) for c in cmd],
        cwd=cwd,
        env=_clean_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _ok(proc: subprocess.CompletedProcess[str]) -> str:
    assert proc.returncode == 0, (
        f"{' '.join(proc.args)} exited {proc.returncode}\n"
        f"--- stdout\n{proc.stdout[-4000:]}\n--- stderr\n{proc.stderr[-4000:]}"
    )
    assert "Traceback" not in proc.stdout + proc.stderr
    return proc.stdout


@dataclass(frozen=True)
class Installed:
    """The wheel, the venv it is installed in, and a working folder outside the checkout."""

    wheel: Path
    venv: Path
    work: Path

    @property
    def python(self) -> Path:
        return self.venv / ("Scripts" if sys.platform == "win32" else "bin") / "python"

    @property
    def sct(self) -> Path:
        return self.venv / ("Scripts" if sys.platform == "win32" else "bin") / "sct"

    def run(self, *args: str | Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
        """Run a command of the venv (``sct`` or ``python``) in the working folder."""
        return _run(args, self.work, timeout)

    def site_packages(self) -> Path:
        out = _ok(
            self.run(self.python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])")
        )
        return Path(out.strip()).resolve()


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Installed:
    base = tmp_path_factory.mktemp("wheel")
    assert not base.resolve().is_relative_to(REPO), "the temporary folder must not be the checkout"
    dist = base / "dist"
    _ok(_run([sys.executable, "-m", "build", "--wheel", "--outdir", dist], REPO, timeout=600))
    wheels = sorted(dist.glob("sctkit-*.whl"))
    assert len(wheels) == 1, wheels
    venv = base / "venv"
    _ok(_run([sys.executable, "-m", "venv", venv], base, timeout=300))
    work = base / "work"
    work.mkdir()
    inst = Installed(wheels[0], venv, work)
    # dependencies (unified-planning, jsonschema, ...) come from the package index: minutes
    _ok(
        inst.run(
            inst.python,
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--no-input",
            wheels[0],
            timeout=900,
        )
    )
    return inst


def test_wheel_contains_the_library(installed: Installed) -> None:
    with zipfile.ZipFile(installed.wheel) as zf:
        names = zf.namelist()
    for sub in LIBRARY_FOLDERS:
        assert any(n.startswith(f"sctkit/_library/{sub}/") for n in names), sub
    assert any(
        n.startswith("sctkit/_library/schemas/") and n.endswith(".schema.json") for n in names
    )
    assert any(n.startswith("sctkit/_library/templates/") and n.endswith(".yaml") for n in names)
    assert not any(n.startswith(("tests/", "docs/", "examples/")) for n in names)


def test_imports_from_the_venv_not_the_checkout(installed: Installed) -> None:
    site = installed.site_packages()
    out = _ok(
        installed.run(
            installed.python, "-c", "import sctkit, sys; print(sctkit.__file__); print(sys.path)"
        )
    )
    module = Path(out.splitlines()[0]).resolve()
    assert module.is_relative_to(site), module
    assert str(REPO) not in out.splitlines()[1], "the checkout is on the venv's sys.path"


def test_bundled_root_is_inside_site_packages(installed: Installed) -> None:
    site = installed.site_packages()
    out = _ok(
        installed.run(
            installed.python, "-c", "import sctkit.dsl.library as l; print(l.bundled_root())"
        )
    )
    root = Path(out.strip()).resolve()
    assert root.is_relative_to(site), f"{root} is not inside {site}"
    assert root == site / "sctkit" / "_library"
    assert not root.is_relative_to(REPO)
    for sub in LIBRARY_FOLDERS:
        assert (root / sub).is_dir(), sub
    assert sorted(p.name for p in (root / "schemas").glob("*.schema.json"))


def test_sct_version(installed: Installed) -> None:
    assert "sct" in _ok(installed.run(installed.sct, "--version"))


def test_sct_validate(installed: Installed) -> None:
    proc = installed.run(installed.sct, "validate")
    _ok(proc)
    assert "checked" in proc.stderr, proc.stderr  # the summary line


def test_sct_compile_with_world(installed: Installed) -> None:
    out = installed.work / "out"
    _ok(installed.run(installed.sct, "compile", "-o", "out", "--world", "kitchen"))
    assert (out / "domain.pddl").is_file()
    assert "(define (domain" in (out / "domain.pddl").read_text(encoding="utf-8")
    fsms = sorted((out / "fsm").rglob("*.json"))
    assert fsms, "no state machines written"
    problem = out / "problems" / "kitchen.pddl"
    assert problem.is_file()
    assert "(define (problem" in problem.read_text(encoding="utf-8")


def test_sct_list(installed: Installed) -> None:
    out = _ok(installed.run(installed.sct, "list"))
    assert "_object" in out
    assert "pick" in out
