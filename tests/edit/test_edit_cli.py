"""``sct edit`` on bad input: one clear line, exit 2; and the server's host check."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.edit.server import check_port


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, ["edit", *args])
    return result.exit_code, result.output


def test_a_missing_template_is_one_clear_line(tmp_path: Path) -> None:
    code, out = run(str(tmp_path / "nope.yaml"))
    assert code == 2 and out.startswith("sct: error: ") and "no such file" in out
    code, out = run("pick_it_up")
    assert code == 2 and "no such file or template" in out and "pick" in out
    code, out = run()
    assert code == 2 and "needs a TEMPLATE" in out
    code, out = run("pick")  # a name is not looked up in the bundled library: never edited
    assert code == 2 and "copy its file first" in out


def test_a_host_that_is_not_this_machine_is_named(library: Path) -> None:
    pick = str(library / "templates" / "pick.yaml")
    for host in ("no-such-host.invalid", "192.0.2.1"):  # unresolvable; TEST-NET-1
        code, out = run(pick, "--host", host, "--port", "0")
        assert code == 2 and f"sct: error: --host {host}: not an address of this machine" in out


def test_a_world_file_names_its_world(library: Path, tmp_path: Path) -> None:
    from sctkit.edit.model import EditorModel

    pick = str(library / "templates" / "pick.yaml")
    code, out = run(pick, "--world", str(library / "templates" / "place.yaml"))
    assert code == 2 and "not a world file" in out
    code, out = run(pick, "--world", str(tmp_path / "nowhere.yaml"))
    assert code == 2 and "--world" in out and "no such file" in out
    other = tmp_path / "flat.yaml"  # a world outside the library: checked with the template
    text = (library / "worlds" / "kitchen.yaml").read_text(encoding="utf-8")
    other.write_text(text.replace("world: kitchen", "world: flat", 1), encoding="utf-8")
    model = EditorModel(
        library / "templates" / "pick.yaml", library=library, world="flat", extra=(other,)
    )
    try:
        assert model.world == "flat" and model.validation.ok, model.validation.lines()
        assert model.checker.command().endswith("flat.yaml")
    finally:
        model.close()


def test_failures_leave_no_scratch_folder(
    library: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    pick = str(library / "templates" / "pick.yaml")
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        assert run(pick, "--port", str(busy.getsockname()[1]))[0] == 2
    assert run(pick, "--object", "blue_mug")[0] == 2
    assert list(scratch.iterdir()) == []


def test_a_port_in_use_is_refused_before_serving(library: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(Exception, match=f"--port {port}: cannot listen"):
            check_port("127.0.0.1", port)
        code, out = run(str(library / "templates" / "pick.yaml"), "--port", str(port))
    assert code == 2 and f"--port {port}: cannot listen on 127.0.0.1:{port}" in out
    code, out = run(str(library / "templates" / "pick.yaml"), "--port", "70000")
    assert code == 2 and "not a port number" in out


def test_an_unknown_object_is_named(library: Path) -> None:
    code, out = run(str(library / "templates" / "pick.yaml"), "--object", "blue_mug")
    assert code == 2 and "--object blue_mug: unknown object" in out and "red_mug" in out


def _wait_for(log: list[str], words: str) -> str:
    import time

    for _ in range(60):
        found = [m for m in log if words in m]
        if found:
            return found[-1]
        time.sleep(0.1)
    raise AssertionError(f"{words!r} never logged: {log}")


def test_a_file_changed_on_disk_is_read_again_when_nothing_is_unsaved(library: Path) -> None:
    """No unsaved edit: the change is read and checked on its own, with no Reload clicked."""
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    path = library / "templates" / "open_drawer.yaml"
    model = EditorModel(path, library=library)
    log: list[str] = []
    server = EditorServer(model, port=0, scene=False, log=log.append)
    try:
        assert model.validation.ok
        text = path.read_text(encoding="utf-8")
        path.write_text(text.replace("to: object.handle", "to: object.handel", 1), encoding="utf-8")
        line = _wait_for(log, "changed on disk: read again")
        assert line.endswith("(1 error)"), line
        assert not model.validation.ok  # what the Validation panel shows
        assert "1 error" in server.validation_md.content
    finally:
        server.close()
        model.close()


def test_a_file_changed_under_unsaved_edits_shows_both(library: Path) -> None:
    from sctkit.edit.document import parse_value
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    path = library / "templates" / "open_drawer.yaml"
    model = EditorModel(path, library=library)
    log: list[str] = []
    server = EditorServer(model, port=0, scene=False, log=log.append)
    try:
        (param,) = [q for q in model.parameters() if q.label.endswith("half_angle")][:1]
        server._changed(param, parse_value("21deg"))
        assert model.file.dirty
        path.write_text(path.read_text(encoding="utf-8") + "oops: [\n", encoding="utf-8")
        line = _wait_for(log, "changed on disk, where it now")
        assert "where it now has " in line and "your unsaved edits are kept" in line, line
        assert model.file.dirty  # the edits are still there
    finally:
        server.close()
        model.close()


def test_a_file_mended_on_disk_is_drawn_after_reload(library: Path) -> None:
    """Opened as broken YAML (nothing to draw), mended in a text editor, reloaded: the states,
    frames, grasps and the preview appear."""
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    path = library / "templates" / "pick.yaml"
    good = path.read_text(encoding="utf-8")
    path.write_text("template: pick\nstates: {a: [\n", encoding="utf-8")
    model = EditorModel(path, library=library)
    server = EditorServer(model, port=0, scene=False, log=lambda _: None)
    try:
        nodes = server.server.scene._handle_from_node_name
        assert not model.states() and not any(n.startswith("/frames/") for n in nodes)
        path.write_text(good, encoding="utf-8")
        server._reload()
        assert model.states()[0] == "approach" and "object `lab_bottle`" in server.header_md.content
        assert "/frames/object/grasp_side_frame" in nodes
        assert any(n.startswith("/grasps/object_") for n in nodes)
        assert any(n.startswith("/preview/constraint/0/cone") for n in nodes)
    finally:
        server.close()
        model.close()


def test_the_mapping_arrows_follow_the_gizmo(library: Path) -> None:
    import numpy as np

    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    model = EditorModel(library / "templates" / "pick.yaml", library=library)
    server = EditorServer(model, port=0, scene=False, log=lambda _: None)
    try:
        assert model.x_command is not None
        moved = np.asarray(model.x_command[:3, 3]) + np.array([0.1, -0.05, 0.02])
        server.gizmo.position = tuple(moved)
        server._gizmo_moved()
        shapes, _ = model.preview()
        arrows = [s for s in shapes if s.kind == "arrow"]
        assert arrows and all(np.allclose(a.vertices[0], moved, atol=1e-6) for a in arrows)
        for a in arrows:  # and what the page was sent is that
            assert server._drawn[f"/preview/{a.name}"][4] == a.vertices.tobytes()
    finally:
        server.close()
        model.close()


@pytest.mark.parametrize("template", ["pick", "open_drawer", "pour"])
def test_no_two_labels_touch_in_any_state(library: Path, template: str) -> None:
    """Every state of a bundled template: the preview's and the frames' labels, wherever they
    are anchored, lie at least a line of text apart."""
    import numpy as np

    from sctkit.edit.model import EditorModel
    from sctkit.edit.preview import LABEL_GAP
    from sctkit.edit.server import EditorServer

    model = EditorModel(library / "templates" / f"{template}.yaml", library=library)
    server = EditorServer(model, port=0, scene=False, log=lambda _: None)
    try:
        for state in model.states():
            server._select(state)
            spots = list(server.label_spots.items())
            assert len(spots) > 3, state
            for i, (a, pa) in enumerate(spots):
                for b, pb in spots[i + 1 :]:
                    gap = float(np.linalg.norm(pa - pb))
                    assert gap >= LABEL_GAP - 1e-9, (state, a, b, gap)
    finally:
        server.close()
        model.close()
