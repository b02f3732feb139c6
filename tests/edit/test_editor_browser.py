"""The editor in a real browser: select a state, break and mend a constraint, save."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

from sctkit.edit.model import EditorModel
from sctkit.edit.server import EditorServer

TIMEOUT_MS = 30_000


def field(page: Any, label: str) -> Any:
    """The input of the control whose visible label is ``label`` (viser 1.1's ``<label for>``
    does not name its input's id, so the input is found in the label's row)."""
    row = "xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]"
    return page.locator("label", has_text=label).first.locator(row).locator("input")


def test_edit_validate_and_save(library: Path, browser: Any, artefacts: Path) -> None:
    path = library / "templates" / "open_drawer.yaml"
    original = path.read_text(encoding="utf-8")
    model = EditorModel(path, library=library)
    log: list[str] = []
    server = EditorServer(model, port=0, log=log.append)
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    try:
        page.goto(server.url)
        page.get_by_text("reports no problems", exact=False).first.wait_for(timeout=TIMEOUT_MS)

        # select a state: its transitions are listed
        page.get_by_role("combobox").first.click()
        page.get_by_role("option", name="pull").click()
        page.get_by_text("release_handle").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_role("combobox").first.click()
        page.get_by_role("option", name="approach").click()
        page.get_by_text("grasp_handle").first.wait_for(timeout=TIMEOUT_MS)

        # an invalid value: the error panel shows what `sct validate` prints
        half_angle = field(page, "active_constraints[1].half_angle")
        assert half_angle.input_value() == "20deg"
        half_angle.fill("25parsec")
        page.get_by_text("error[E-unit]", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        assert any("E-unit" in line and "parsec" in line for line in model.validation.lines())
        page.get_by_text("error[E-unit]", exact=False).first.scroll_into_view_if_needed()
        page.screenshot(path=str(artefacts / "editor_error.png"))

        # mended, then saved
        half_angle.fill("25deg")
        page.get_by_text("reports no problems", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_role("button", name="Save").first.click()
        page.get_by_text("saved open_drawer.yaml", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        page.screenshot(path=str(artefacts / "editor_saved.png"))
    finally:
        print("\n".join(log))
        page.close()
        server.close()
        model.close()

    saved = path.read_text(encoding="utf-8")
    assert "half_angle: 25deg" in saved
    changed = [
        (a, b) for a, b in zip(original.splitlines(), saved.splitlines(), strict=True) if a != b
    ]
    assert changed == [(a, a.replace("half_angle: 20deg", "half_angle: 25deg")) for a, _ in changed]
    assert len(changed) == 1
    comments = [line for line in original.splitlines() if "#" in line]
    assert comments and all(line in saved.splitlines() for line in comments)
    for extra in ([], ["--library", str(library)]):
        done = subprocess.run(
            [sys.executable, "-m", "sctkit", "validate", *extra, str(path)],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stdout + done.stderr


def _inside_view(camera: Any, points: Any, aspect: float) -> list[bool]:
    """Whether each point (base frame, as the scene draws it) projects inside the camera's
    view (a pinhole at ``camera.position`` looking at ``camera.look_at``, z up)."""
    import numpy as np

    eye, look = np.asarray(camera.position, float), np.asarray(camera.look_at, float)
    forward = (look - eye) / np.linalg.norm(look - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half = np.tan(float(camera.fov) / 2)
    out = []
    for p in np.asarray(points, float).reshape(-1, 3):
        v = p - eye
        depth = float(v @ forward)
        ok = depth > 0 and abs(v @ up) <= half * depth and abs(v @ right) <= half * aspect * depth
        out.append(bool(ok))
    return out


def test_every_state_is_framed_in_the_view(library: Path, browser: Any, artefacts: Path) -> None:
    """Each state of every bundled template selected in the page: the camera the page then
    has sees the state's constraints (where each is drawn) and the commanded pose; a
    screenshot of each is kept."""
    import time

    for path in sorted((library / "templates").glob("*.yaml")):
        template = path.stem
        model = EditorModel(path, library=library)
        server = EditorServer(model, port=0, log=lambda _: None)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        try:
            page.goto(server.url)
            page.get_by_text("reports no problems", exact=False).first.wait_for(timeout=TIMEOUT_MS)
            for state in model.states():
                page.get_by_role("combobox").first.click()
                page.get_by_role("option", name=state, exact=True).click()
                deadline = time.monotonic() + 10
                while model.state != state and time.monotonic() < deadline:
                    time.sleep(0.05)
                time.sleep(0.5)  # the camera's update reaches the page
                shapes, _ = model.preview()
                anchors = [  # where each is drawn: its first vertex, or its frame's origin
                    s.vertices[0] if len(s.vertices) else s.pose[:3, 3]
                    for s in shapes
                    if s.kind != "boundary"
                ]
                if model.x_command is not None:
                    anchors.append(model.x_command[:3, 3])
                (client,) = server.server.get_clients().values()
                # the 3D view: the page less the validation panel docked at its left (380 px)
                seen = _inside_view(client.camera, anchors, aspect=(1400 - 380) / 900)
                assert all(seen), (template, state, seen)
                page.screenshot(path=str(artefacts / f"editor_{template}_{state}.png"))
        finally:
            page.close()
            server.close()
            model.close()
