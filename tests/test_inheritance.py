"""Inheritance: the lookup order, the overriding rules, provenance, polymorphism."""

from __future__ import annotations

from pathlib import Path

import sctkit


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def test_lookup_order_and_provenance(bundled: sctkit.CheckResult) -> None:
    rl = bundled.resolved
    mug = rl.objects["red_mug"]
    assert mug.lineage == ("_mug", "_container", "_graspable", "_object")
    # the object overrides its class; the class's own values come from the class file
    assert mug.attributes["color"].owner == "red_mug"
    assert mug.attributes["color"].value == "red"
    assert mug.attributes["mass"].owner == "_mug"
    assert mug.attributes["mass"].mark.file.endswith("_mug.yaml")
    assert mug.frames["grasp_side"].mark.line > 0
    # tasks are extended: inherited first, in order
    names = mug.task_names
    assert names.index("pick") < names.index("drink_from_mug")
    assert set(rl.classes["_graspable"].task_names) <= set(names)


def test_polymorphism_new_object_gets_its_class_templates(tmp_path: Path) -> None:
    cup = write(
        tmp_path, "blue_cup.yaml", "object: blue_cup\nclass: _mug\nattributes: {color: blue}\n"
    )
    result = sctkit.check([cup])
    assert result.ok, [d.format() for d in result.report]
    rl = result.resolved
    assert rl.objects["blue_cup"].task_names == rl.objects["red_mug"].task_names
    files = sctkit.compile_library(rl)
    for template in rl.objects["blue_cup"].task_names:
        assert f"fsm/{template}/blue_cup.json" in files


def test_attribute_type_may_not_change(tmp_path: Path) -> None:
    cup = write(tmp_path, "cup.yaml", "object: odd_cup\nclass: _mug\nattributes: {mass: heavy}\n")
    (d,) = sctkit.check([cup]).report.errors
    assert d.code == "E-override" and d.mark is not None and d.mark.line == 3
    assert "number" in d.message and "_mug" in d.message


def test_subclass_replaces_frames_whole_and_merges_by_key(tmp_path: Path) -> None:
    cls = write(
        tmp_path,
        "_tall_mug.yaml",
        "class: _tall_mug\nextends: _mug\nframes: {opening: {xyz: [0, 0, 0.2]}}\n",
    )
    obj = write(tmp_path, "tall.yaml", "object: tall\nclass: _tall_mug\n")
    rl = sctkit.check([cls, obj]).resolved
    tall = rl.objects["tall"]
    assert tall.frames["opening"].value == {"xyz": [0, 0, 0.2]}
    assert tall.frames["grasp_side"].owner == "_mug"
    assert tall.derives_from("_container") and not tall.derives_from("_bottle")
