"""Safe YAML loading that remembers where every key and value was written.

PyYAML composes the text into a node graph (marks included); we build plain Python values from
the nodes ourselves, so that

- only the plain data tags are accepted (``!!python/object`` and every custom tag are refused),
- a duplicate key is an error instead of silently keeping the last value,
- keys are always strings as written (YAML 1.1 would turn a key ``on`` into ``True``),
- alias expansion and nesting depth are bounded (no "billion laughs"),
- every value's position is kept in :attr:`Document.marks`, keyed by its path.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sctkit.dsl.diagnostics import Diagnostic, Mark

try:  # the C composer is ~10x faster and keeps the same marks
    _Loader: type = yaml.CSafeLoader
except AttributeError:  # pragma: no cover - PyYAML built without libyaml
    _Loader = yaml.SafeLoader

MAX_BYTES = 1 << 20
"""Largest file accepted (1 MiB); SCT sources are a few kB."""
MAX_DEPTH = 64
"""Deepest nesting accepted."""
MAX_NODES = 200_000
"""Most nodes visited, counting every alias expansion."""

Path_ = tuple[str | int, ...]

_PLAIN_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:timestamp",
}
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"
_STR = "tag:yaml.org,2002:str"
# YAML 1.2 reads `1e-5` as a number; PyYAML's YAML 1.1 rules need a dot (`1.0e-5`)
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


@dataclass
class Document:
    """One parsed YAML file: its data as plain Python values, and where each value was written."""

    path: Path
    """The file on disk."""
    display: str
    """The name shown in diagnostics (relative to the library root where possible)."""
    data: Any
    """The document as dicts, lists, str, int, float, bool and None."""
    marks: dict[Path_, Mark] = field(default_factory=dict)
    """Position of the value at each path (path = tuple of keys and list indices)."""
    key_marks: dict[Path_, Mark] = field(default_factory=dict)
    """Position of the key that introduces the value at each path."""
    refused: set[Path_] = field(default_factory=set)
    """Paths whose value the loader refused (reported already; None stands in)."""

    def mark(self, path: Path_ = (), *, key: bool = False) -> Mark:
        """Where the value (or, with ``key``, its key) at ``path`` was written.

        Falls back to the nearest enclosing value when the path itself has no mark (for example a
        key that is missing).
        """
        p = tuple(path)
        if key and p in self.key_marks:
            return self.key_marks[p]
        while p not in self.marks and p:
            p = p[:-1]
        return self.marks.get(p, Mark(self.display, 1, 1))

    @property
    def kind(self) -> str | None:
        """The file kind: its first key (``class``, ``object``, ``template`` ...)."""
        if isinstance(self.data, dict) and self.data:
            return str(next(iter(self.data)))
        return None


def _mark(display: str, ymark: Any) -> Mark:
    return Mark(display, ymark.line + 1, ymark.column + 1)


class _TooLarge(Exception):
    def __init__(self, what: str, node: yaml.Node) -> None:
        self.what = what
        self.node = node


class _Builder:
    def __init__(self, display: str) -> None:
        self.display = display
        self.marks: dict[Path_, Mark] = {}
        self.key_marks: dict[Path_, Mark] = {}
        self.problems: list[Diagnostic] = []
        self.placeholders: set[Path_] = set()
        """Paths whose value was refused (a bad tag): the schema need not complain again."""
        self.count = 0
        # one constructor per document: its cache would otherwise keep every node alive
        self.scalars = yaml.SafeLoader("")

    def m(self, node: yaml.Node) -> Mark:
        return _mark(self.display, node.start_mark)

    def build(self, node: yaml.Node, path: Path_) -> Any:
        self.count += 1
        if self.count > MAX_NODES:
            raise _TooLarge(f"more than {MAX_NODES} values (alias expansion?)", node)
        if len(path) > MAX_DEPTH:
            raise _TooLarge(f"nested deeper than {MAX_DEPTH} levels", node)
        self.marks.setdefault(path, self.m(node))
        if isinstance(node, yaml.MappingNode):
            if node.tag != _MAP:
                return self._bad_tag(node, path)
            out: dict[str, Any] = {}
            for knode, vnode in node.value:
                if not isinstance(knode, yaml.ScalarNode):
                    self.problems.append(
                        Diagnostic("E-type", "a mapping key must be a plain name", self.m(knode))
                    )
                    continue
                key = knode.value
                if knode.tag == "tag:yaml.org,2002:merge" or (key == "<<" and knode.style is None):
                    self.problems.append(
                        Diagnostic(
                            "E-yaml",
                            "merge keys ('<<') are not supported",
                            self.m(knode),
                            "write the keys out, or use an anchor for the whole value",
                        )
                    )
                    continue
                if key in out:
                    first = self.key_marks.get((*path, key))
                    self.problems.append(
                        Diagnostic(
                            "E-duplicate-key",
                            f"duplicate key '{key}'",
                            self.m(knode),
                            f"first given at line {first.line}" if first else None,
                        )
                    )
                    continue
                self.key_marks[(*path, key)] = self.m(knode)
                out[key] = self.build(vnode, (*path, key))
            return out
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ:
                return self._bad_tag(node, path)
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        if node.tag not in _PLAIN_TAGS:
            return self._bad_tag(node, path)
        if node.tag == "tag:yaml.org,2002:timestamp":
            return node.value  # a date is kept as the text written; no field expects one
        plain = isinstance(node, yaml.ScalarNode) and not node.style
        try:
            if node.tag == _STR and plain and _EXPONENT_FLOAT.match(node.value):
                value = float(node.value)
            else:
                value = self.scalars.construct_object(node)
            if isinstance(value, float) and not math.isfinite(value):
                # no field takes NaN or an infinity, and a check that compares with one passes
                self.placeholders.add(path)
                self.problems.append(
                    Diagnostic(
                        "E-value",
                        f"'{node.value}' is not a finite number",
                        self.m(node),
                        "every number must be finite",
                    )
                )
                return None
            if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
                # no field means anything this large, and float() of it would overflow
                self.placeholders.add(path)
                self.problems.append(Diagnostic("E-value", "the number is too large", self.m(node)))
                return None
            return value
        except (yaml.YAMLError, ValueError) as exc:
            self.problems.append(Diagnostic("E-yaml", f"bad scalar: {exc}", self.m(node)))
            return None

    def _bad_tag(self, node: yaml.Node, path: Path_) -> None:
        self.placeholders.add(path)
        self.problems.append(
            Diagnostic(
                "E-tag",
                f"tag '{node.tag}' is not allowed",
                self.m(node),
                "only plain data (mappings, lists, strings, numbers, booleans) is read",
            )
        )
        return None


def _yaml_error(display: str, exc: yaml.YAMLError, source: str) -> Diagnostic:
    ymark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    context_mark = getattr(exc, "context_mark", None)
    if ymark is not None and context_mark is not None and ymark.index >= len(source.rstrip()):
        ymark = context_mark  # "found end of stream": the construct that is left open
    mark = _mark(display, ymark) if ymark is not None else Mark(display, 1, 1)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    text = f"{context}, {problem}" if context else str(problem)
    lines = source.splitlines()
    here = lines[mark.line - 1] if 0 < mark.line <= len(lines) else ""
    if "\t" in here[: mark.column] or "\t" in problem:
        col = here.index("\t") + 1 if "\t" in here else mark.column
        return Diagnostic(
            "E-tab",
            "tab character where YAML allows only spaces",
            Mark(display, mark.line, col),
            "indent YAML with spaces, not tabs",
        )
    if "expected a single document" in text:
        return Diagnostic("E-yaml", "more than one YAML document", mark, "one definition per file")
    return Diagnostic("E-yaml", text.strip().replace("\n", " "), mark)


def _too_deep(text: str) -> Any:
    """The mark where nesting first exceeds :data:`MAX_DEPTH`, from the flat event stream."""
    depth = 0
    for event in yaml.parse(text, Loader=_Loader):
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                return event.start_mark
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1
    return None


def parse_text(text: str, path: Path, display: str) -> tuple[Document | None, list[Diagnostic]]:
    """Parse YAML text into a :class:`Document`, or return the problems that prevent it."""
    start = Mark(display, 1, 1)
    try:
        too_deep = _too_deep(text)
        if too_deep is not None:
            return None, [
                Diagnostic(
                    "E-size",
                    f"document is nested deeper than {MAX_DEPTH} levels",
                    _mark(display, too_deep),
                )
            ]
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        # PyYAML >= 6.0.5 stops a flow nested ~1000 deep itself, in its scanner, before the
        # parse events reach our count: the same problem, said the same way
        if "maximum nesting depth" in str(getattr(exc, "problem", "") or ""):
            where = getattr(exc, "problem_mark", None)
            return None, [
                Diagnostic(
                    "E-size",
                    f"document is nested deeper than {MAX_DEPTH} levels",
                    _mark(display, where) if where is not None else start,
                )
            ]
        return None, [_yaml_error(display, exc, text)]
    except RecursionError:
        return None, [Diagnostic("E-size", f"nested deeper than {MAX_DEPTH} levels", start)]
    if node is None:
        return None, [Diagnostic("E-empty", "the file holds no YAML document", start)]
    builder = _Builder(display)
    try:
        data = builder.build(node, ())
    except _TooLarge as exc:
        return None, [Diagnostic("E-size", f"document is {exc.what}", builder.m(exc.node))]
    doc = Document(path, display, data, builder.marks, builder.key_marks, builder.placeholders)
    return doc, builder.problems


def load_file(path: Path, display: str) -> tuple[Document | None, list[Diagnostic]]:
    """Read and parse one YAML file; never raises on bad content."""
    start = Mark(display, 1, 1)
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            return None, [
                Diagnostic("E-size", f"file is {size} bytes; the limit is {MAX_BYTES}", start)
            ]
        raw = path.read_bytes()
    except OSError as exc:
        return None, [Diagnostic("E-io", f"cannot read file: {exc.strerror or exc}", start)]
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        line_start = before[before.rfind(b"\n") + 1 :]
        col = len(line_start.decode("utf-8", errors="replace")) + 1
        return None, [
            Diagnostic(
                "E-encoding",
                f"byte 0x{raw[exc.start]:02x} is not valid UTF-8",
                Mark(display, line, col),
                "save the file as UTF-8",
            )
        ]
    if text.startswith("\ufeff"):
        text = text[1:]
    if not text.strip():
        return None, [Diagnostic("E-empty", "the file is empty", start)]
    return parse_text(text, path, display)
