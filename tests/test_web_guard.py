"""Only the user's own page reaches sctkit's web servers (``sctkit/web_guard.py``): raw HTTP
and websocket requests to a running editor and tablet view, each refused before viser sees it,
and the rules on their own."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from sctkit.web_guard import HostGuard


def test_the_rules() -> None:
    g = HostGuard("127.0.0.1", 8080)
    assert g.token is None and g.query() == ""
    ok = "127.0.0.1"
    assert g.why_refused(["127.0.0.1:8080"], ["http://127.0.0.1:8080"], ok) == ""
    assert g.why_refused(["localhost:8080"], [], ok) == ""
    assert g.why_refused(["evil.example:8080"], [], ok) == "addressed to evil.example:8080"
    assert g.why_refused(["127.0.0.1:8080"], ["http://evil.example"], ok).startswith("from a page")
    # DNS rebinding: the page's origin and the Host it sends name the attacker's host
    assert g.why_refused(["evil.example:8080"], ["http://evil.example:8080"], ok) != ""
    # a page of another port on this machine is another origin
    assert g.why_refused(["127.0.0.1:8080"], ["http://127.0.0.1:9999"], ok) != ""
    assert g.why_refused(["127.0.0.1:8080"], [], "10.0.0.7") == "from 10.0.0.7, not this machine"
    assert g.why_refused(["127.0.0.1:8080", "evil:1"], [], ok) == "with 2 Host headers"
    assert g.why_refused([], [], ok) == "with 0 Host headers"


def test_any_address_needs_the_token_and_still_checks_the_origin() -> None:
    g = HostGuard("0.0.0.0", 8080, token="s3cret")
    assert g.query() == "?token=s3cret"
    host = ["192.168.1.5:8080"]
    assert "token" in g.why_refused(host, [], "10.0.0.7")
    assert "token" in g.why_refused(host, [], "10.0.0.7", token="wrong")
    assert g.why_refused(host, [], "10.0.0.7", token="s3cret") == ""
    assert g.why_refused(host, [], "10.0.0.7", cookie="a=1; sct_token=s3cret") == ""
    foreign = ["http://evil.example"]
    assert g.why_refused(host, foreign, "10.0.0.7", cookie="sct_token=s3cret").startswith("from a")
    assert HostGuard("0.0.0.0", 8080).token != HostGuard("0.0.0.0", 8080).token  # random


def _raw(port: int, request: bytes) -> bytes:
    """Send ``request`` in one write; the response's first line and headers."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(request)
        data = b""
        while b"\r\n\r\n" not in data:
            chunk = s.recv(4096)
            if not chunk:
                break
            data += chunk
    return data


def _handshake(port: int, *headers: str, frame: bytes = b"") -> bytes:
    lines = [
        "GET / HTTP/1.1",
        "Upgrade: websocket",
        "Connection: Upgrade",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version: 13",
        *headers,
    ]
    return _raw(port, ("\r\n".join(lines) + "\r\n\r\n").encode() + frame)


@pytest.fixture
def editor(library_copy: Path) -> Iterator[tuple[Any, list[str]]]:
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    model = EditorModel(library_copy / "templates" / "open_drawer.yaml", library=library_copy)
    log: list[str] = []
    server = EditorServer(model, port=0, scene=False, log=log.append)
    yield server, log
    server.close()
    model.close()


def test_the_editor_refuses_foreign_requests_before_the_handshake(
    editor: tuple[Any, list[str]],
) -> None:
    server, log = editor
    port = server.port
    mine = f"Host: 127.0.0.1:{port}"
    # the user's own page: upgraded
    assert _handshake(port, mine, f"Origin: http://127.0.0.1:{port}").startswith(b"HTTP/1.1 101")
    # a page of another site, with a frame in the same write: refused, the frame never read
    frame = bytes([0x82, 0x85, 1, 2, 3, 4]) + bytes(
        b ^ k for b, k in zip(b"hello", b"\1\2\3\4\1", strict=True)
    )
    refused = _handshake(port, mine, "Origin: http://evil.example", frame=frame)
    assert refused.startswith(b"HTTP/1.1 403"), refused
    # DNS rebinding (a foreign Host), two Host headers, the page itself from another site
    assert _handshake(port, f"Host: evil.example:{port}").startswith(b"HTTP/1.1 403")
    assert _handshake(port, mine, "Host: evil.example").startswith(b"HTTP/1.1 400")
    page = _raw(port, f"GET / HTTP/1.1\r\nHost: evil.example:{port}\r\n\r\n".encode())
    assert page.startswith(b"HTTP/1.1 403")
    assert any("from a page of http://evil.example" in m for m in log), log
    assert any("with 2 Host headers" in m for m in log), log
    assert not any("Traceback" in m for m in log)


def test_the_tablet_view_has_the_same_guard() -> None:
    from types import SimpleNamespace

    from sctkit.gui.tablet import TabletServer

    log: list[str] = []
    tablet = TabletServer(SimpleNamespace(), port=0, log=log.append)  # no simulation needed
    try:
        port = tablet.port
        mine = f"Host: 127.0.0.1:{port}"
        assert _handshake(port, mine).startswith(b"HTTP/1.1 101")
        assert _handshake(port, mine, "Origin: http://evil.example").startswith(b"HTTP/1.1 403")
        assert _handshake(port, f"Host: attacker.example:{port}").startswith(b"HTTP/1.1 403")
        assert _handshake(port, mine, mine).startswith(b"HTTP/1.1 400")
    finally:
        tablet.close()
    assert len(log) == 3, log


def test_an_editor_on_any_address_serves_only_with_its_token(library_copy: Path) -> None:
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    model = EditorModel(library_copy / "templates" / "open_drawer.yaml", library=library_copy)
    server = EditorServer(model, host="0.0.0.0", port=0, scene=False, log=lambda _: None)
    try:
        port, token = server.port, server.guard.token
        assert server.url.endswith(f"/?token={token}")
        host = f"Host: 127.0.0.1:{port}"
        assert _raw(port, f"GET / HTTP/1.1\r\n{host}\r\n\r\n".encode()).startswith(b"HTTP/1.1 403")
        page = _raw(port, f"GET /?token={token} HTTP/1.1\r\n{host}\r\n\r\n".encode())
        assert page.startswith(b"HTTP/1.1 200"), page[:200]
        assert f"Set-Cookie: sct_token={token}; HttpOnly; SameSite=Strict".encode() in page
        cookie = f"Cookie: sct_token={token}"
        assert _handshake(port, host, cookie).startswith(b"HTTP/1.1 101")
        assert _handshake(port, host).startswith(b"HTTP/1.1 403")
        foreign = "Origin: http://evil.example"
        assert _handshake(port, host, cookie, foreign).startswith(b"HTTP/1.1 403")
    finally:
        server.close()
        model.close()
