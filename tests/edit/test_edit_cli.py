"""``sct edit`` on bad input: one clear line, exit 2; and the server's host check."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.edit.server import HostGuard, check_port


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


def test_only_the_bound_host_is_served() -> None:
    guard = HostGuard("127.0.0.1", 8080)
    assert guard.why_refused("127.0.0.1:8080", "http://127.0.0.1:8080", "127.0.0.1") == ""
    assert guard.why_refused("localhost:8080", "http://localhost:8080", "127.0.0.1") == ""
    assert "evil.example" in guard.why_refused("evil.example:8080", None, "127.0.0.1")
    assert "a page of" in guard.why_refused("127.0.0.1:8080", "http://evil.example", "127.0.0.1")
    assert "not this machine" in guard.why_refused("127.0.0.1:8080", None, "10.0.0.7")
    assert HostGuard("0.0.0.0", 8080).why_refused("anything:1", "http://x", "10.0.0.7") == ""


def test_a_websocket_from_another_site_is_closed(library: Path) -> None:
    """A page of another site that opens the editor's websocket is shut out at once."""
    import viser
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    model = EditorModel(library / "templates" / "open_drawer.yaml", library=library)
    log: list[str] = []
    server = EditorServer(model, port=0, scene=False, log=log.append)
    url = f"ws://127.0.0.1:{server.port}"
    try:
        with connect(
            url, origin="http://evil.example", subprotocols=[f"viser-v{viser.__version__}"]
        ) as ws:
            with pytest.raises(ConnectionClosed) as closed:
                for _ in range(1000):
                    ws.recv(timeout=10)
            assert closed.value.rcvd is not None and closed.value.rcvd.code == 1008
        assert any("refused a connection from a page of http://evil.example" in m for m in log)
    finally:
        server.close()
        model.close()


def test_a_file_changed_while_open_is_reported(library: Path) -> None:
    import time

    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    path = library / "templates" / "open_drawer.yaml"
    model = EditorModel(path, library=library)
    log: list[str] = []
    server = EditorServer(model, port=0, scene=False, log=log.append)
    try:
        path.write_text(path.read_text(encoding="utf-8") + "# theirs\n", encoding="utf-8")
        for _ in range(50):
            if any("changed by another program" in m for m in log):
                break
            time.sleep(0.1)
        assert any("Save will not overwrite it" in m for m in log), log
    finally:
        server.close()
        model.close()
