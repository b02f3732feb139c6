"""Who may use sctkit's web servers (``sct edit``, ``sct run --gui``): the user's own page.

Both servers are viser apps. :func:`guard_server` puts one check in front of every request
the server receives, page, files and websocket alike, *before* it is answered or upgraded: a
refused request gets an HTTP error and nothing it carried reaches viser (a GUI update sent in
the same write as a refused handshake is never read). A request is served when:

- it has exactly one ``Host`` header, naming the address served (on loopback: ``127.0.0.1``,
  ``localhost`` or ``[::1]`` with the port); a DNS-rebinding page's requests name its own host;
- its ``Origin``, if any, is that same host: a page of another site open in the user's browser
  cannot drive the server;
- bound to loopback, it comes from this machine;
- bound to any other address (``--host 0.0.0.0``), it carries the server's token: the URL
  printed on stderr ends in ``?token=...``; the page loaded with it gets the token as a
  cookie (``HttpOnly``, ``SameSite=Strict``) that its files and websocket then carry, as
  notebook servers do.

viser offers no hook for this: the check wraps the ``process_request`` of the websockets
server viser starts (found by its port), the one place every request passes through.
"""

from __future__ import annotations

import gc
import hmac
import secrets
import time
from collections.abc import Callable
from http import HTTPStatus
from typing import Any

__all__ = ["LOOPBACK", "HostGuard", "guard_server"]

LOOPBACK = frozenset({"127.0.0.1", "localhost", "::1", "[::1]"})
COOKIE = "sct_token"
REPEAT_S = 10.0
"""A refusal is reported once per reason in this many seconds (pages retry many times a second)."""


class HostGuard:
    """Which requests to serve (see the module docstring).

    Args:
        host: The bound address.
        port: The bound port.
        token: Required unless bound to loopback (default: a new random one there).
    """

    def __init__(self, host: str, port: int, token: str | None = None) -> None:
        self.host, self.port = host, port
        self.loopback = host in LOOPBACK
        self.token = None if self.loopback else (token or secrets.token_urlsafe(24))
        names = LOOPBACK if self.loopback else {host}
        self.allowed = {f"{n}:{port}" for n in names} | ({*names} if port == 80 else set())

    def query(self) -> str:
        """What the URL printed for the user ends in (``?token=...``, or nothing)."""
        return "" if self.token is None else f"?token={self.token}"

    def why_refused(
        self,
        hosts: list[str],
        origins: list[str],
        peer: str | None,
        *,
        token: str | None = None,
        cookie: str | None = None,
    ) -> str:
        """Why a request is refused, or ``""`` when it is served.

        Args:
            hosts: Its ``Host`` headers (exactly one is served).
            origins: Its ``Origin`` headers (none, or one naming the served host).
            peer: The address it came from.
            token: The ``token`` of its URL's query, if any.
            cookie: Its ``Cookie`` header, if any.
        """
        if len(hosts) != 1:
            return f"with {len(hosts)} Host headers"
        host = hosts[0].strip().lower()
        if self.loopback:
            if peer is not None and peer not in {"127.0.0.1", "::1"}:
                return f"from {peer}, not this machine"
            if host not in self.allowed:
                return f"addressed to {hosts[0]}"
        elif not self._has_token(token, cookie):
            return "without the server's token (open the URL printed on its terminal)"
        if len(origins) > 1:
            return f"with {len(origins)} Origin headers"
        if origins and origins[0] not in {"null", ""}:
            netloc = origins[0].split("://", 1)[-1].rstrip("/").lower()
            if netloc != host:
                return f"from a page of {origins[0]}"
        return ""

    def _has_token(self, token: str | None, cookie: str | None) -> bool:
        assert self.token is not None  # not loopback
        given = [token] if token else []
        for part in (cookie or "").split(";"):
            name, _, value = part.strip().partition("=")
            if name == COOKIE:
                given.append(value)
        return any(hmac.compare_digest(g, self.token) for g in given)


def _query_token(path: str) -> str | None:
    from urllib.parse import parse_qs, urlsplit

    values = parse_qs(urlsplit(path).query).get("token")
    return values[0] if values else None


def _websockets_server(port: int) -> Any:
    """The websockets server viser listens with on ``port``."""
    from websockets.asyncio.server import Server

    for obj in gc.get_objects():
        sockets = obj.server.sockets if isinstance(obj, Server) and obj.server else ()
        if any(s.getsockname()[1] == port for s in sockets):
            return obj
    raise RuntimeError(f"no websockets server listens on port {port} (viser changed?)")


def guard_server(server: Any, guard: HostGuard, log: Callable[[str], None], what: str) -> None:
    """Check every request of the viser ``server`` with ``guard`` before viser sees it.

    Args:
        log: Where a refusal is reported (once per reason every :data:`REPEAT_S` seconds).
        what: The server's name in those lines (``sct edit``).
    """
    ws_server = _websockets_server(server.get_port())
    inner = ws_server.process_request
    last: dict[str, float] = {}

    def process_request(connection: Any, request: Any) -> Any:
        headers = request.headers
        peer = connection.remote_address[0] if connection.remote_address else None
        token = _query_token(request.path)
        cookies = headers.get_all("Cookie")
        why = guard.why_refused(
            headers.get_all("Host"),
            headers.get_all("Origin"),
            peer,
            token=token,
            cookie="; ".join(cookies) if cookies else None,
        )
        if why:
            now = time.monotonic()
            if now - last.get(why, -REPEAT_S) >= REPEAT_S:
                last[why] = now
                log(f"{what}: refused a request {why} (not repeated for {REPEAT_S:g} s)")
            status = HTTPStatus.BAD_REQUEST if why.startswith("with ") else HTTPStatus.FORBIDDEN
            return connection.respond(status, f"refused: {why}\n")
        response = inner(connection, request) if inner is not None else None
        if response is not None and token is not None and guard.token is not None:
            response.headers["Set-Cookie"] = (
                f"{COOKIE}={guard.token}; HttpOnly; SameSite=Strict; Path=/"
            )
        return response

    ws_server.process_request = process_request
