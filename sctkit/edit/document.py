"""A template file opened for editing: round-trip YAML, atomic and conflict-safe saves.

The document is held twice: as the text on disk when it was opened (:attr:`EditedFile.disk`)
and as a ruamel.yaml round-trip tree that the editor reads and changes (:meth:`EditedFile.set`).
The text of the edited document (:attr:`EditedFile.text`) changes only where a value changed:

- a scalar (or a short flow list) replaced by another is spliced into the text at the span the
  YAML composer reports for it, rendered in flow style (valid in block and flow context), and
  the result is read back to check it holds the new value: every other byte is kept;
- anything else (or a splice that does not read back) is the ruamel.yaml round-trip dump of the
  tree laid over the original text line by line (:func:`overlay`): a line the edit did not
  change is kept byte for byte, even where ruamel would have formatted it differently.

Values typed by the author are read with the same YAML rules as the DSL's loader (PyYAML's safe
loader), so ``25deg`` is a string, ``0.7`` a number and ``[0, object.travel]`` a list.

Saving (:meth:`EditedFile.save`) is atomic (a temporary file in the same folder, then
``os.replace``) and refuses to overwrite a file that changed on disk since it was opened (its
modification time, size and SHA-256 are compared), writes nowhere outside the folder the user
opened, and writes an invalid document only when asked to (``confirm_invalid``), after keeping
the last valid version on disk as ``NAME.valid`` beside it (for ``pick.yaml``:
``pick.yaml.valid``, a name the library loader does not read as YAML). When a save is refused
because the file changed or vanished, the edits are written to ``NAME.conflict`` beside it, so
that nothing is lost.
"""

from __future__ import annotations

import difflib
import hashlib
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sctkit.errors import SctError

__all__ = [
    "CONFLICT_SUFFIX",
    "VALID_SUFFIX",
    "ChangedOnDiskError",
    "EditedFile",
    "InvalidDocumentError",
    "OutsideFolderError",
    "SaveError",
    "SaveResult",
    "UnwritableError",
    "overlay",
    "parse_value",
    "plain",
    "render_value",
    "splice",
]

VALID_SUFFIX = ".valid"
"""Appended to a file's name for the last valid version kept when an invalid one is saved."""
CONFLICT_SUFFIX = ".conflict"
"""Appended to a file's name for the edits that could not be saved over a changed file."""

PathKey = tuple[str | int, ...]
"""A path into the document: mapping keys and list indices (as the loader's marks use)."""


class SaveError(SctError):
    """A save that did not happen; the message says why and what was kept."""


class ChangedOnDiskError(SaveError):
    """The file changed (or was deleted) on disk since it was opened."""


class InvalidDocumentError(SaveError):
    """The document does not validate and the author has not confirmed saving it anyway."""


class OutsideFolderError(SaveError):
    """A write that would land outside the folder the user opened."""


class UnwritableError(SaveError):
    """The folder (or file) cannot be written."""


@dataclass(frozen=True)
class Fingerprint:
    """What a file looked like on disk: modification time, size and content hash."""

    mtime_ns: int
    size: int
    sha256: str

    @classmethod
    def of(cls, path: Path) -> Fingerprint | None:
        """The fingerprint of ``path``, or None when it does not exist."""
        try:
            st = path.stat()
            data = path.read_bytes()
        except FileNotFoundError:
            return None
        return cls(st.st_mtime_ns, st.st_size, hashlib.sha256(data).hexdigest())


@dataclass(frozen=True)
class SaveResult:
    """What a save wrote."""

    path: Path
    """The file written."""
    kept_valid: Path | None
    """Where the previous valid version was kept (invalid saves only)."""


def _yaml() -> Any:
    from ruamel.yaml import YAML

    y = YAML(typ="rt")
    y.preserve_quotes = True
    y.width = 4096  # never re-wrap a long flow mapping
    y.indent(mapping=2, sequence=4, offset=2)
    return y


def parse_value(text: str) -> Any:
    """A value typed by the author, read as the DSL's loader reads YAML (``25deg`` a string,
    ``0.7`` a float, ``[0, 0.4]`` a list); an empty text is an empty string.

    Raises:
        yaml.YAMLError: The text is not a YAML value.
    """
    import yaml

    if not text.strip():
        return ""
    return yaml.load(text, Loader=_loader())


def plain(value: Any) -> Any:
    """A value with ruamel.yaml's round-trip types (``ScalarFloat``, ``CommentedSeq``, ...)
    turned into the plain Python types they stand for."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, str):
        return str(value)
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def render_value(value: Any) -> str:
    """A plain value as one line of flow-style YAML (valid inside ``{...}`` and ``[...]``)."""
    import yaml

    text = yaml.safe_dump([value], default_flow_style=True, width=1 << 20, allow_unicode=True)
    return text.strip()[1:-1]


def _compose(text: str) -> Any:
    import yaml

    return yaml.compose(text, Loader=_loader())


def _node_at(root: Any, path: PathKey) -> Any:
    """The YAML node at ``path`` below the composed ``root`` (None if there is none)."""
    import yaml

    node = root
    for key in path:
        if isinstance(node, yaml.MappingNode):
            node = next((v for k, v in node.value if k.value == key), None)
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int):
            node = node.value[key] if 0 <= key < len(node.value) else None
        else:
            return None
        if node is None:
            return None
    return node


def splice(
    text: str, path: PathKey, value: Any, root: Any = None, spelling: str | None = None
) -> tuple[str, Any] | None:
    """``text`` with the scalar (or flow list of scalars) at ``path`` replaced by ``value``,
    every other character kept, and the new text composed; None when that cannot be done (then
    use the round trip). ``root``: ``text`` composed already; ``spelling``: how to write the
    value (default :func:`render_value`), e.g. as the file on disk had it (``0.30``)."""
    import yaml
    from yaml.constructor import SafeConstructor

    try:
        node = _node_at(_compose(text) if root is None else root, path)
    except yaml.YAMLError:
        return None
    if node is None or isinstance(node, yaml.MappingNode):
        return None
    if isinstance(node, yaml.SequenceNode) and (
        not node.flow_style or any(not isinstance(v, yaml.ScalarNode) for v in node.value)
    ):
        return None
    if isinstance(node, yaml.ScalarNode) and node.style in ("|", ">"):
        return None
    if isinstance(value, dict) or (
        isinstance(value, list) and any(isinstance(v, dict | list) for v in value)
    ):
        return None
    start, end = node.start_mark.index, node.end_mark.index
    out = text[:start] + (render_value(value) if spelling is None else spelling) + text[end:]
    try:  # read it back: the new text must hold the new value there
        new_root = _compose(out)
        new_node = _node_at(new_root, path)
        if new_node is None or SafeConstructor().construct_document(new_node) != value:
            return None
    except yaml.YAMLError:
        return None
    return out, new_root


def _loader() -> Any:
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _dump(tree: Any) -> str:
    out = io.StringIO()
    _yaml().dump(tree, out)
    return out.getvalue()


def overlay(original: str, baseline: str, edited: str) -> str:
    """The edits between ``baseline`` and ``edited`` applied to ``original``.

    ``baseline`` is the unedited tree as ruamel.yaml dumps it, ``edited`` the edited tree;
    both differ from ``original`` only where ruamel re-spelled a line. Each changed block of
    ``baseline → edited`` replaces the lines of ``original`` it corresponds to (found through
    the lines that ``original`` and ``baseline`` share); a block inside a re-spelled region
    takes that whole region from ``edited``. Lines outside the changed blocks stay as they were.
    """
    if baseline == original:
        return edited
    o, b, e = (s.splitlines(keepends=True) for s in (original, baseline, edited))
    b_to_o: dict[int, int] = {}
    for block in difflib.SequenceMatcher(None, b, o, autojunk=False).get_matching_blocks():
        for k in range(block.size):
            b_to_o[block.a + k] = block.b + k
    out = list(o)
    ops = [op for op in difflib.SequenceMatcher(None, b, e, autojunk=False).get_opcodes()]
    for tag, i1, i2, j1, j2 in reversed(ops):
        if tag == "equal":
            continue
        mapped = [b_to_o[k] for k in range(i1, i2) if k in b_to_o]
        if mapped and len(mapped) == i2 - i1 and mapped == list(range(mapped[0], mapped[-1] + 1)):
            out[mapped[0] : mapped[-1] + 1] = e[j1:j2]  # lines the original shares: replaced
            continue
        if i1 == i2 and (i1 - 1 in b_to_o or i1 in b_to_o):  # an insertion beside a shared line
            at = b_to_o[i1 - 1] + 1 if i1 - 1 in b_to_o else b_to_o[i1]
            out[at:at] = e[j1:j2]
            continue
        # widen [i1, i2) until both ends touch lines shared with the original
        lo = i1 - 1
        while lo >= 0 and lo not in b_to_o:
            lo -= 1
        hi = i2
        while hi < len(b) and hi not in b_to_o:
            hi += 1
        o_lo = b_to_o[lo] + 1 if lo >= 0 else 0
        o_hi = b_to_o[hi] if hi < len(b) else len(o)
        out[o_lo:o_hi] = b[lo + 1 : i1] + e[j1:j2] + b[i2:hi]
    return "".join(out)


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())


class EditedFile:
    """One YAML file being edited in the folder the user opened.

    Args:
        path: The file.
        folder: The folder writes must stay in (default: the file's folder).

    Raises:
        SaveError: The file is outside ``folder`` or cannot be read.
    """

    def __init__(self, path: Path, folder: Path | None = None) -> None:
        self.path = path.resolve()
        self.folder = (folder or path.parent).resolve()
        if not _inside(self.path, self.folder):
            raise OutsideFolderError(f"{path} is not inside the opened folder {self.folder}")
        self.reload()

    def reload(self) -> None:
        """(Re)read the file from disk, dropping the edits."""
        try:
            raw = self.path.read_bytes()
            self.disk = raw.decode("utf-8")
        except FileNotFoundError:
            raise SaveError(f"{self.path}: no such file") from None
        except UnicodeDecodeError:
            raise SaveError(f"{self.path}: not UTF-8 text") from None
        except OSError as exc:
            raise SaveError(f"{self.path}: cannot read: {exc.strerror or exc}") from None
        self.fingerprint = Fingerprint.of(self.path)
        self.tree: Any = None
        self.parse_error: str | None = None
        try:
            self.tree = _yaml().load(self.disk)
        except Exception as exc:  # ruamel raises many kinds; the validator reports the detail
            self.parse_error = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        self._baseline: str | None = None  # the tree's dump, made when first needed
        self._text = self.disk
        self._root: Any = None  # the text composed by PyYAML, once spliced
        self._disk_root: Any = None  # the disk's text composed, when first needed
        self.disk_valid: bool | None = None
        """Whether the text on disk validated (set by the editor after each check)."""

    @property
    def text(self) -> str:
        """The edited document, formatted as the author wrote it except where edited."""
        return self._text

    @property
    def dirty(self) -> bool:
        """Whether there are edits not on disk."""
        return self._text != self.disk

    def get(self, path: PathKey) -> Any:
        """The value at ``path`` in the edited tree (KeyError/IndexError when absent)."""
        node = self.tree
        for key in path:
            node = node[key]
        return node

    def set(self, path: PathKey, value: Any) -> None:
        """Set the value at ``path`` (the key must exist); re-render :attr:`text`."""
        if self.tree is None or not path:
            raise SaveError("the file is not valid YAML: edit it in a text editor first")
        parent = self.get(path[:-1])
        parent[path[-1]] = value
        value = plain(value)
        spliced = splice(self._text, path, value, self._root, self._spelling_on_disk(path, value))
        if spliced is not None:
            self._text, self._root = spliced
            return
        # ruamel.yaml writes "\n": a file written with "\r\n" throughout is laid over as "\n"
        # and given its "\r\n" back (else no line would match and the file end up mixed).
        # The comments ruamel.yaml read from such a file keep their "\r": dropped from both
        # dumps, or a comment after an edited mapping came back ending in "\r\r\n"
        crlf = "\r\n" in self.disk and self.disk.count("\r\n") == self.disk.count("\n")
        if self._baseline is None:
            baseline = _dump(_yaml().load(self.disk))
            self._baseline = baseline.replace("\r", "") if crlf else baseline
        original = self.disk.replace("\r\n", "\n") if crlf else self.disk
        dumped = _dump(self.tree)
        text = overlay(original, self._baseline, dumped.replace("\r", "") if crlf else dumped)
        self._text = text.replace("\n", "\r\n") if crlf else text
        self._root = None

    def _spelling_on_disk(self, path: PathKey, value: Any) -> str | None:
        """How the file on disk writes ``value`` at ``path``, if it has that value there."""
        import yaml
        from yaml.constructor import SafeConstructor

        try:
            if self._disk_root is None:
                self._disk_root = _compose(self.disk)
            node = _node_at(self._disk_root, path)
            if node is None or SafeConstructor().construct_document(node) != value:
                return None
        except yaml.YAMLError:
            return None
        return self.disk[node.start_mark.index : node.end_mark.index]

    def changed_on_disk(self) -> str | None:
        """Why the file on disk is no longer the one opened, or None when it is."""
        now = Fingerprint.of(self.path)
        if now is None:
            return "was deleted"
        if self.fingerprint is None or now.sha256 != self.fingerprint.sha256:
            return "was changed by another program"
        return None

    def _write(self, target: Path, text: str) -> None:
        """Atomically write ``text`` to ``target`` (inside the folder)."""
        if not _inside(target, self.folder):
            raise OutsideFolderError(f"refusing to write {target}: outside {self.folder}")
        from sctkit.files import OutputError, write_atomic

        try:
            write_atomic(target, text.encode("utf-8"), self.folder)
        except OutputError as exc:
            raise UnwritableError(f"{exc}; the edits are kept in the editor") from None
        except OSError as exc:
            raise UnwritableError(
                f"cannot write {target}: {exc.strerror or exc}; the edits are kept in the editor"
            ) from None

    def save(self, *, valid: bool, confirm_invalid: bool = False) -> SaveResult:
        """Write the edited document to its file.

        Args:
            valid: Whether the edited document validates.
            confirm_invalid: The author confirmed saving an invalid document.

        Raises:
            ChangedOnDiskError: The file changed or vanished since it was opened (the edits
                are then written to ``NAME.conflict``).
            InvalidDocumentError: ``valid`` is false and ``confirm_invalid`` is not given.
            UnwritableError: The folder cannot be written.
            OutsideFolderError: The target is outside the opened folder.
        """
        why = self.changed_on_disk()
        if why is not None:
            copy = self.path.with_name(self.path.name + CONFLICT_SUFFIX)
            note = ""
            try:
                self._write(copy, self._text)
                note = f"; your edits were written to {copy.name}"
            except SaveError as exc:
                note = f"; your edits are kept in the editor ({exc})"
            raise ChangedOnDiskError(
                f"{self.path.name} {why} since it was opened: not overwritten{note}; "
                "reload it to continue from the version on disk"
            )
        if not valid and not confirm_invalid:
            note = (
                f"the last valid version is kept as {self.path.name}{VALID_SUFFIX}"
                if self.disk_valid
                else "the version on disk does not validate either"
            )
            raise InvalidDocumentError(
                f"{self.path.name} does not validate: confirm to save it anyway ({note})"
            )
        kept = None
        if not valid and self.disk_valid:
            kept = self.path.with_name(self.path.name + VALID_SUFFIX)
            self._write(kept, self.disk)
        self._write(self.path, self._text)
        self.disk = self._text
        self._baseline = self._disk_root = None
        self.fingerprint = Fingerprint.of(self.path)
        self.disk_valid = valid
        return SaveResult(self.path, kept)
