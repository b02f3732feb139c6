"""Writing the user's files: atomically, into regular files only, all or nothing.

Every file sctkit writes goes through :func:`write_atomic` (one file) or :func:`write_all`
(a set, such as ``sct compile``'s artefacts): the data goes to a temporary file beside the
target, which then replaces it in one rename, so a reader never sees half a file and a failed
write leaves the old one. What they refuse, before anything is written (:class:`OutputError`,
one line):

- a target that exists and is not a regular file (a folder, a FIFO, a device node,
  ``/dev/stdout``), or a symlink to one;
- a target outside the folder it is written into (a symlink, or a name with ``..``);
- a name longer than the file system allows.

A file that existed keeps its permission bits; a new one gets ``0666`` less the umask, as
``open()`` would give it (``mkstemp`` alone makes every file ``0600``).
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

from sctkit.errors import UsageError

__all__ = ["OutputError", "atomic_writer", "check_target", "write_all", "write_atomic"]

NAME_MAX = 255
"""The longest file name (bytes) of the common file systems."""


class OutputError(UsageError):
    """A file sctkit was asked to write and will not (one line, exit 2)."""


def _new_mode() -> int:
    """``0666`` less the process's umask (read without changing it for more than a moment)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def check_target(target: Path, folder: Path | None = None) -> Path:
    """The path to write ``target`` at, resolved, once it is allowed (see the module docstring).

    Args:
        folder: The folder the write must stay in (default: ``target``'s own folder).

    Raises:
        OutputError: Why it cannot be written.
    """
    for part in target.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise OutputError(f"{target}: a file name is longer than {NAME_MAX} bytes")
    base = (folder if folder is not None else target.parent).resolve()
    resolved = target.resolve()
    try:
        st = target.stat()  # follows links as the write would (/dev/stdout: /proc/self/fd/1)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"{target}: cannot be written: {exc.strerror or exc}") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        what = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        raise OutputError(f"{target}: {what}; sctkit writes only regular files")
    if not resolved.is_relative_to(base):
        raise OutputError(
            f"{target}: leads outside {base} (through a symlink or '..'); "
            "write to a file in that folder"
        )
    return resolved


def _temporary(target: Path, data: bytes) -> str:
    """``data`` in a temporary file beside ``target`` with the mode it will have."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".sct-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        mode = target.stat().st_mode & 0o7777 if target.exists() else _new_mode()
        os.chmod(tmp, mode)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp


def _bytes(data: str | bytes) -> bytes:
    return data.encode("utf-8") if isinstance(data, str) else data


def write_atomic(target: Path, data: str | bytes, folder: Path | None = None) -> Path:
    """Write ``data`` (text as UTF-8, as given) to ``target`` in one rename.

    Raises:
        OutputError: The target is refused (:func:`check_target`).
        OSError: The file system refused the write; the old file is untouched.
    """
    resolved = check_target(target, folder)
    tmp = _temporary(resolved, _bytes(data))
    try:
        os.replace(tmp, resolved)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return resolved


def write_all(files: Mapping[str, str | bytes], out: Path) -> list[Path]:
    """Write every file (a path relative to ``out`` -> its data) or none.

    All targets are checked first, then every temporary file is written; only when all of them
    are does each replace its target (renames, which do not fail for want of space).

    Raises:
        OutputError: A target is refused; nothing was written.
        OSError: Writing a temporary file failed; nothing was replaced.
    """
    out = out.resolve()
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: not a folder")
    targets = [(check_target(out / rel, out), data) for rel, data in sorted(files.items())]
    temps: list[tuple[str, Path]] = []
    try:
        for target, data in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            temps.append((_temporary(target, _bytes(data)), target))
    except BaseException:
        for tmp, _ in temps:
            Path(tmp).unlink(missing_ok=True)
        raise
    for tmp, target in temps:
        os.replace(tmp, target)
    return [target for _, target in temps]


@contextmanager
def atomic_writer(target: Path, folder: Path | None = None) -> Iterator[TextIO]:
    """A text file to write ``target`` through, a line at a time: it replaces ``target`` when
    the block ends, and is removed, leaving ``target`` as it was, when the block raises.

    Raises:
        OutputError: The target is refused (:func:`check_target`), before the block runs.
    """
    resolved = check_target(target, folder)
    tmp = _temporary(resolved, b"")
    try:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            yield fh
        os.replace(tmp, resolved)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
