"""Saving edited templates: round trip, atomic writes, conflicts, invalid documents, folders."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from sctkit.dsl.library import bundled_root
from sctkit.edit.document import (
    CONFLICT_SUFFIX,
    VALID_SUFFIX,
    ChangedOnDiskError,
    EditedFile,
    InvalidDocumentError,
    OutsideFolderError,
    UnwritableError,
    overlay,
    parse_value,
    render_value,
    splice,
)
from sctkit.edit.model import EditorModel

HALF_ANGLE = ("states", "approach", "active_constraints", 1, "half_angle")  # the cone


@pytest.fixture
def drawer(tmp_path: Path) -> Path:
    path = tmp_path / "open_drawer.yaml"
    shutil.copy(bundled_root() / "templates" / "open_drawer.yaml", path)
    return path


def test_a_scalar_edit_changes_one_line_only(drawer: Path) -> None:
    f = EditedFile(drawer)
    before = f.text
    f.set(HALF_ANGLE, "25deg")
    diff = [(a, b) for a, b in zip(before.splitlines(), f.text.splitlines(), strict=True) if a != b]
    assert diff == [
        (
            "      - {type: cone, frame: object.grasp_bar, axis: -x, half_angle: 20deg, "
            "orient: true}",
            "      - {type: cone, frame: object.grasp_bar, axis: -x, half_angle: 25deg, "
            "orient: true}",
        )
    ]
    assert f.dirty and f.get(HALF_ANGLE) == "25deg"


@pytest.mark.parametrize(
    "template", sorted(p.name for p in (bundled_root() / "templates").glob("*.yaml"))
)
def test_every_bundled_template_survives_edits_unchanged_elsewhere(
    tmp_path: Path, template: str
) -> None:
    """Edits of scalars spread over the file, each undone: the text is the original again."""
    path = tmp_path / template
    shutil.copy(bundled_root() / "templates" / template, path)
    f = EditedFile(path)
    model = EditorModel.__new__(EditorModel)  # only the parameter listing is used
    model.file = f
    params = [p for s in model.states() for p in model.parameters(s)]
    for p in params[:: max(1, len(params) // 8)]:  # 8 of them, spread over the file
        if isinstance(p.value, bool) or p.value is None:
            continue
        f.set(p.path, "edited_value" if not isinstance(p.value, list) else [1, 2])
        assert yaml.safe_load(f.text) is not None
        f.set(p.path, p.value)
    assert f.text == f.disk


def test_round_trip_fallback_keeps_untouched_lines() -> None:
    """Where ruamel re-spells a line, the overlay keeps the author's spelling of it."""
    original = "a: 1  # one\nb: {any: [{force: 1}, {trigger: true}]}\nc: [1, 2]\n"
    baseline = "a: 1  # one\nb: {any: [force: 1, trigger: true]}\nc: [1, 2]\n"
    edited = "a: 2  # one\nb: {any: [force: 1, trigger: true]}\nc: [1, 2]\n"
    assert overlay(original, baseline, edited) == "a: 2  # one\n" + original.split("\n", 1)[1]


def test_values_are_read_and_written_as_the_dsl_reads_them() -> None:
    assert parse_value("25deg") == "25deg"
    assert parse_value("0.7") == 0.7
    assert parse_value("[0, object.travel]") == [0, "object.travel"]
    assert render_value("a, b") == "'a, b'"  # quoted: safe inside a flow mapping
    text = "x: {k: 1, j: 2}\n"
    out = splice(text, ("x", "k"), "a, b")
    assert out is not None and yaml.safe_load(out[0]) == {"x": {"k": "a, b", "j": 2}}


def test_save_is_atomic_and_refuses_a_file_changed_on_disk(drawer: Path) -> None:
    f = EditedFile(drawer)
    f.set(HALF_ANGLE, "25deg")
    theirs = drawer.read_text(encoding="utf-8") + "# changed by another editor\n"
    drawer.write_text(theirs, encoding="utf-8")
    with pytest.raises(ChangedOnDiskError, match="changed by another program"):
        f.save(valid=True)
    assert drawer.read_text(encoding="utf-8") == theirs  # not overwritten
    kept = drawer.with_name(drawer.name + CONFLICT_SUFFIX)
    assert "half_angle: 25deg" in kept.read_text(encoding="utf-8")  # nothing lost
    f.reload()
    f.set(HALF_ANGLE, "30deg")
    f.save(valid=True)
    assert "half_angle: 30deg" in drawer.read_text(encoding="utf-8")
    assert not [p for p in drawer.parent.iterdir() if p.name.endswith(".tmp")]


def test_a_deleted_file_is_not_silently_recreated(drawer: Path) -> None:
    f = EditedFile(drawer)
    f.set(HALF_ANGLE, "25deg")
    drawer.unlink()
    with pytest.raises(ChangedOnDiskError, match="was deleted"):
        f.save(valid=True)
    assert "25deg" in drawer.with_name(drawer.name + CONFLICT_SUFFIX).read_text(encoding="utf-8")


def test_an_invalid_document_needs_confirming_and_keeps_the_last_valid_one(drawer: Path) -> None:
    original = drawer.read_text(encoding="utf-8")
    f = EditedFile(drawer)
    f.disk_valid = True
    f.set(HALF_ANGLE, "25parsec")
    with pytest.raises(InvalidDocumentError, match="confirm"):
        f.save(valid=False)
    assert drawer.read_text(encoding="utf-8") == original
    result = f.save(valid=False, confirm_invalid=True)
    assert result.kept_valid == drawer.with_name(drawer.name + VALID_SUFFIX)
    assert result.kept_valid.read_text(encoding="utf-8") == original
    assert "25parsec" in drawer.read_text(encoding="utf-8")
    f.set(HALF_ANGLE, "26parsec")  # invalid again: the valid copy is not replaced by it
    f.save(valid=False, confirm_invalid=True)
    assert result.kept_valid.read_text(encoding="utf-8") == original


def test_an_unwritable_folder_is_reported_without_losing_edits(
    drawer: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As root the folder cannot be made read-only: the OS refusal is simulated."""
    import tempfile

    def refuse(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied")

    f = EditedFile(drawer)
    f.set(HALF_ANGLE, "25deg")
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(UnwritableError, match="Permission denied; the edits are kept"):
        f.save(valid=True)
    assert "25deg" in f.text and "20deg" in drawer.read_text(encoding="utf-8")


def test_writes_stay_in_the_opened_folder(tmp_path: Path, drawer: Path) -> None:
    inner = tmp_path / "inner"
    inner.mkdir()
    with pytest.raises(OutsideFolderError):
        EditedFile(drawer, folder=inner)
    link = inner / "open_drawer.yaml"
    link.symlink_to(drawer)  # a link out of the folder is refused too
    with pytest.raises(OutsideFolderError):
        EditedFile(link, folder=inner)


def test_the_editor_opens_an_invalid_template_and_draws_what_it_can(drawer: Path) -> None:
    text = drawer.read_text(encoding="utf-8").replace(
        "frame: object.pull, axis: x", "frame: object.pul, axis: x"
    )
    drawer.write_text(text, encoding="utf-8")
    model = EditorModel(drawer)
    try:
        assert any("E-frame" in line and "pul" in line for line in model.validation.lines())
        update = model.select("approach")
        assert any(s.kind == "cone" for s in update.shapes)
    finally:
        model.close()


def test_a_file_written_with_crlf_keeps_its_line_ends(drawer: Path) -> None:
    """A mapping replaced (the round trip, which writes "\\n") in a "\\r\\n" file: only the
    lines of that mapping change, and every line still ends in "\\r\\n"."""
    lf = drawer.read_text(encoding="utf-8")
    drawer.write_bytes(lf.replace("\n", "\r\n").encode("utf-8"))
    f = EditedFile(drawer)
    f.set(("states", "approach", "robot"), {"damping": 0.5})
    f.set(HALF_ANGLE, "25deg")
    assert f.text.count("\r\n") == f.text.count("\n")
    drawer.write_text(lf, encoding="utf-8")  # the same edits of the "\n" file
    reference = EditedFile(drawer)
    reference.set(("states", "approach", "robot"), {"damping": 0.5})
    reference.set(HALF_ANGLE, "25deg")
    assert f.text == reference.text.replace("\n", "\r\n")
    assert len(f.text.splitlines()) == len(lf.splitlines()) - 7  # 8 lines (3 comments) became 1
