"""The ``sct edit`` page: a viser app over :class:`~sctkit.edit.model.EditorModel`.

The page lists the template's states and the selected state's transitions, shows every
parameter of the state as a control, the check's diagnostics (the lines ``sct validate``
prints) in the *Validation* panel, and in 3D the robot and the world (MuJoCo's geoms at the
home posture, loaded in the background), the bound objects' frames (named, with axes), grasps
as ghost hands, and the state's preview (:mod:`sctkit.edit.preview`). A gizmo gives the
commanded pose; the constrained pose (the state's active constraints applied to it) follows it
live. Sliders give a virtual input ``u`` that steps the state's input mappings at 30 Hz.

The server binds to ``127.0.0.1`` unless told otherwise, and serves only the user's own page
(:mod:`sctkit.web_guard`: the bound host, a same-origin page, a token when not on loopback);
every refusal is printed on stderr.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import socket
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sized
from typing import Any, cast

import numpy as np

from sctkit.edit.document import SaveError, parse_value
from sctkit.edit.model import EditorModel, Parameter, Update
from sctkit.edit.preview import Shape, frames_preview, spread_labels
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array
from sctkit.web_guard import HostGuard, guard_server

__all__ = ["EditorServer", "check_port", "draw_geoms", "value_text"]

INPUT_RATE_HZ = 30.0


def check_port(host: str, port: int) -> None:
    """Fail with a clear message when ``host:port`` cannot be bound (viser would silently
    take the next free port); with ``port`` 0, whether ``host`` is an address of this machine."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError as exc:
            if isinstance(exc, socket.gaierror) or exc.errno == errno.EADDRNOTAVAIL:
                raise UsageError(
                    f"--host {host}: not an address of this machine: {exc.strerror or exc}; "
                    "serve on 127.0.0.1 (the default) or one of its own addresses"
                ) from None
            raise UsageError(
                f"--port {port}: cannot listen on {host}:{port}: {exc.strerror or exc}; "
                "choose another port with --port N (or --port 0 for any free one)"
            ) from None


def start_viser(host: str, port: int) -> Any:
    """A quiet :class:`viser.ViserServer`: its banner goes to stderr, never to stdout (which
    carries a command's output, e.g. ``sct run --gui --format json``)."""
    import viser

    with contextlib.redirect_stdout(sys.stderr):
        server = viser.ViserServer(host=host, port=port, verbose=False)

    def at_exit() -> None:  # runs before viser's own exit handler, which prints
        stop_viser(server)

    _AT_EXIT[id(server)] = at_exit
    atexit.register(at_exit)
    return server


_AT_EXIT: dict[int, Callable[[], None]] = {}
"""The exit handler of each running server of :func:`start_viser`."""


def stop_viser(server: Any) -> None:
    """Stop a server from :func:`start_viser` (its goodbye goes to stderr too)."""
    handler = _AT_EXIT.pop(id(server), None)
    if handler is None:
        return  # stopped already
    atexit.unregister(handler)
    with contextlib.redirect_stdout(sys.stderr), contextlib.suppress(Exception):
        server.stop()


def draw_geoms(
    sc: Any,
    mdl: Any,
    data: Any,
    prefix: str,
    log: Callable[[str], None],
    stop: Callable[[], bool] = lambda: False,
    frames: Mapping[int, str] | None = None,
) -> dict[int, Any]:
    """MuJoCo's visible geoms (boxes, spheres, cylinders, capsules, meshes; not group 3 and
    up, not transparent) into the viser scene ``sc`` under ``prefix``, where ``data`` has them.
    ``frames``: body -> the scene path of a frame the caller keeps at that body's pose; the
    body's geoms are drawn in it, at their pose in the body's frame.

    Returns:
        Geom id -> its scene handle (whose ``position`` and ``wxyz`` move it).
    """
    import mujoco

    handles: dict[int, Any] = {}
    for g in range(mdl.ngeom):
        if stop():
            break
        rgba = mdl.geom_rgba[g]
        if mdl.geom_matid[g] >= 0:
            rgba = mdl.mat_rgba[mdl.geom_matid[g]]
        if rgba[3] < 0.05 or mdl.geom_group[g] >= 3:
            continue
        body = int(mdl.geom_bodyid[g])
        frame = frames.get(body) if frames else None
        name = f"{prefix}/geom{g}"
        pos, rot = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3)
        if frame is not None:  # in the body's frame
            r_body = data.xmat[body].reshape(3, 3)
            pos, rot = r_body.T @ (pos - data.xpos[body]), r_body.T @ rot
            name = f"{frame}/geom{g}"
        wxyz = se3.matrix_to_quat(rot)
        color = (int(255 * rgba[0]), int(255 * rgba[1]), int(255 * rgba[2]))
        size = mdl.geom_size[g]
        kind = int(mdl.geom_type[g])
        try:
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                handles[g] = sc.add_box(name, color, 2 * size, position=pos, wxyz=wxyz)
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                handles[g] = sc.add_icosphere(name, float(size[0]), color, position=pos, wxyz=wxyz)
            elif kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
                handles[g] = sc.add_cylinder(
                    name, float(size[0]), float(2 * size[1]), color, position=pos, wxyz=wxyz
                )
            elif kind == mujoco.mjtGeom.mjGEOM_MESH:
                mid = int(mdl.geom_dataid[g])
                va, vn = int(mdl.mesh_vertadr[mid]), int(mdl.mesh_vertnum[mid])
                fa, fn = int(mdl.mesh_faceadr[mid]), int(mdl.mesh_facenum[mid])
                handles[g] = sc.add_mesh_simple(
                    name,
                    mdl.mesh_vert[va : va + vn].astype(np.float32),
                    mdl.mesh_face[fa : fa + fn].astype(np.uint32),
                    color=color,
                    position=pos,
                    wxyz=wxyz,
                )
        except Exception as exc:  # one odd geom must not stop the rest
            log(f"geom {g} not drawn: {exc}")
    return handles


def value_text(value: Any) -> str:
    """A document value as the author would type it (``true``, ``[0, object.travel]``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, list):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return str(value)


def _md_text(text: str) -> str:
    """``text`` shown as written in a markdown panel (its ``_``, ``*``, ``[``... escaped)."""
    return "".join("\\" + c if c in "\\`*_{}[]<>()#+-.!|" else c for c in text)


def _counted(items: Sized, word: str) -> str:
    """``"2 errors"``, ``"1 warning"``, ``""`` for none."""
    n = len(items)
    return f"{n} {word}{'s' if n != 1 else ''}" if n else ""


def _wxyz(t: Array) -> Array:
    return np.asarray(se3.matrix_to_quat(np.asarray(t)[:3, :3]), dtype=float)


class EditorServer:
    """Serve the editor of ``model`` on ``host:port``.

    Args:
        model: The editor's state.
        host: Address to bind (default loopback).
        port: Port (0: any free port).
        log: Where messages for the terminal go (default: stderr).
        scene: Draw the robot and world from the MuJoCo scene (in the background).
        token: The token a page must carry when ``host`` is not loopback (default: random).
    """

    def __init__(
        self,
        model: EditorModel,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        log: Callable[[str], None] | None = None,
        scene: bool = True,
        token: str | None = None,
    ) -> None:
        check_port(host, port)
        self.model = model
        self.log = log or (lambda line: print(line, file=sys.stderr, flush=True))
        self.lock = threading.RLock()
        self.server = start_viser(host, port)
        self.host, self.port = host, self.server.get_port()
        self.guard = HostGuard(host, self.port, token)
        guard_server(self.server, self.guard, self.log, "sct edit")
        self._param_handles: list[Any] = []
        self._shape_names: set[str] = set()
        self._drawn: dict[str, tuple[Any, ...]] = {}
        self._frame_labels: list[Array] = []  # where the frames' labels are (base frame)
        self.label_spots: dict[str, Array] = {}
        """Where each label of the preview and the frames is drawn (base frame)."""
        self._gizmo_at: Array | None = None
        self._constrained_at: Array | None = None
        self._pending_invalid = False
        self._value_refused = False  # the status line shows a value that was not applied
        self._closed = threading.Event()
        self._build_gui()
        self._draw_frames()
        first = model.select(model.state) if model.state else model.revalidate()
        self.apply(first)
        self._frame_view(first.shapes)
        if scene:
            threading.Thread(target=self._draw_scene, daemon=True).start()
        self._input_thread = threading.Thread(target=self._input_loop, daemon=True)
        self._input_thread.start()

    @property
    def url(self) -> str:
        """The page's address, with the token when not on loopback (:mod:`sctkit.web_guard`)."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/{self.guard.query()}"

    def close(self) -> None:
        self._closed.set()
        stop_viser(self.server)

    # --- GUI --------------------------------------------------------------------------------

    def _build_gui(self) -> None:
        gui, m = self.server.gui, self.model
        gui.configure_theme(control_width="large")
        self.server.scene.set_up_direction("+z")
        # plain lights: an environment map takes ~20 s to prepare in a software-rendered browser
        self.server.scene.configure_environment_map(None)
        self.server.scene.configure_default_lights(True, cast_shadow=False)
        self.server.scene.add_light_ambient("/ambient", intensity=1.2)
        self.header_md = gui.add_markdown(self._header())
        states = m.states() or ["(no states)"]
        self.state_dropdown = gui.add_dropdown(
            "State", tuple(states), initial_value=m.state or states[0]
        )
        self.state_dropdown.on_update(lambda _: self._select(self.state_dropdown.value))
        self.save_button = gui.add_button("Save", color="green")
        self.save_button.on_click(lambda _: self._save(confirm=False))
        self.confirm_button = gui.add_button("Save invalid anyway", color="red", visible=False)
        self.confirm_button.on_click(lambda _: self._save(confirm=True))
        self.reload_button = gui.add_button("Reload from disk")
        self.reload_button.on_click(lambda _: self._reload())
        # the status line and the validation in a panel of their own, docked at the left:
        # in view while the long parameter list of the main panel is scrolled and edited
        self.check_panel = gui.add_panel()
        with self.check_panel.add_tab("Validation"):
            self.status_md = gui.add_markdown("")
            self.validation_md = gui.add_markdown("")
        self.check_panel.dock_left()
        self.check_panel.set_width(380)
        with gui.add_folder("Transitions"):
            self.transitions_md = gui.add_markdown("")
        self.params_folder = gui.add_folder("Parameters")
        with gui.add_folder("Virtual input u"):
            n = int(m.fsm.get("inputs", 3)) if m.fsm else 3
            self.u_sliders = [
                gui.add_slider(f"u[{i}]", min=-1.0, max=1.0, step=0.05, initial_value=0.0)
                for i in range(n)
            ]
            reset = gui.add_button("Reset pose")
            reset.on_click(lambda _: self._reset_pose())
        self.gizmo = self.server.scene.add_transform_controls("/command", scale=0.15)
        self.gizmo.on_update(lambda _: self._gizmo_moved())
        self.constrained_frame = self.server.scene.add_frame(
            "/constrained", axes_length=0.08, axes_radius=0.004
        )
        self._ghost_hand("/constrained/hand", (240, 200, 60))
        self.server.scene.add_label("/constrained/label", "constrained pose")
        self._rebuild_parameters()

    def _header(self) -> str:
        m = self.model
        return (
            f"**sct edit** `{m.file.path.name}` — template `{m.template}`, object "
            f"`{m.object}`, world `{m.world}`"
        )

    def _ghost_hand(self, name: str, color: tuple[int, int, int]) -> None:
        """A simple hand at a frame: palm behind the origin, fingers along +x."""
        sc = self.server.scene
        sc.add_box(f"{name}/palm", color, (0.03, 0.08, 0.06), position=(-0.04, 0, 0), opacity=0.4)
        for y in (-0.03, 0.03):
            sc.add_box(
                f"{name}/finger{'ab'[y > 0]}",
                color,
                (0.05, 0.012, 0.02),
                position=(0.0, y, 0),
                opacity=0.4,
            )

    def _status(self, text: str) -> None:
        self.status_md.content = text
        self.log(f"sct edit: {text}")

    def _rebuild_parameters(self) -> None:
        for h in self._param_handles:
            h.remove()
        self._param_handles = []
        gui = self.server.gui
        with self.params_folder:
            for p in self.model.parameters():
                self._param_handles.append(self._control(gui, p))
        self.transitions_md.content = (
            "\n".join(
                f"- → **{to}** when `{cond}`"
                for to, cond in self.model.transitions(self.model.state or "")
            )
            or "(none)"
        )

    def _control(self, gui: Any, p: Parameter) -> Any:
        if isinstance(p.value, bool):
            h = gui.add_checkbox(p.label, initial_value=p.value)
            h.on_update(lambda _: self._changed(p, h.value))
        else:
            h = gui.add_text(p.label, initial_value=value_text(p.value))
            h.on_update(lambda _: self._changed_text(p, h.value))
        return h

    def _changed_text(self, p: Parameter, text: str) -> None:
        try:
            value = parse_value(text)
        except Exception as exc:
            self._status(f"{p.label}: not a YAML value ({str(exc).splitlines()[0]}); not applied")
            self._value_refused = True
            return
        self._changed(p, value)

    def _changed(self, p: Parameter, value: Any) -> None:
        with self.lock:
            try:
                update = self.model.set_value(p.path, value)
            except (SaveError, KeyError, IndexError, TypeError) as exc:
                self._status(f"{p.label}: cannot set: {exc}")
                self._value_refused = True
                return
            if self._value_refused:  # the refusal shown is no longer true
                self._value_refused = False
                self.status_md.content = ""
            self.apply(update)

    def _select(self, state: str) -> None:
        with self.lock:
            if state not in self.model.states():
                return
            update = self.model.select(state)
            self._rebuild_parameters()
            self.apply(update)
            self._frame_view(update.shapes)

    # --- drawing ----------------------------------------------------------------------------

    def _short(self, text: str) -> str:
        """``text`` with the folder of the edited file left out of its paths (a path with no
        space cannot wrap, and widened the panel past its edge)."""
        folder = str(self.model.file.path.parent.resolve())
        shown = [folder, str(self.model.file.path.parent)]
        for f in sorted({f for f in shown if f not in (".", "")}, key=len, reverse=True):
            text = text.replace(f + "/", "")
        return text

    def _frame_view(self, shapes: tuple[Shape, ...]) -> None:
        """Point the camera (new pages' and open ones') at the state's target, the commanded
        pose and its constraints, from behind the chair's right, far enough to see them all."""
        m = self.model
        # a mesh, a line or an arrow is drawn in the base frame (its vertices); a frame at
        # its pose
        points = [
            np.asarray(s.vertices, dtype=float).reshape(-1, 3)
            if len(s.vertices)
            else np.asarray([s.pose[:3, 3]])
            for s in shapes
            if s.kind != "boundary"  # the whole-body boundaries span the room
        ]
        if m.x_command is not None:
            points.append(m.x_command[:3, 3][None, :])
        if not points:
            return
        cloud = np.concatenate(points)
        cloud = cloud[np.all(np.isfinite(cloud), axis=1)]
        if not len(cloud):
            return
        lo, hi = cloud.min(axis=0), cloud.max(axis=0)
        centre, radius = (lo + hi) / 2, max(0.15, float(np.linalg.norm(hi - lo)) / 2)
        away = np.array([-0.45, -0.75, 0.45]) / np.linalg.norm([-0.45, -0.75, 0.45])
        position = centre + away * (2.2 * radius + 0.2)
        cam = self.server.initial_camera
        cam.look_at, cam.position = tuple(centre), tuple(position)
        for client in self.server.get_clients().values():
            with contextlib.suppress(Exception):  # a page that closed meanwhile
                # position first: setting it keeps the orientation (and so moves the point
                # looked at); look_at then turns the camera to the centre
                client.camera.position = tuple(position)
                client.camera.look_at = tuple(centre)

    def apply(self, update: Update) -> None:
        """Show an update: the diagnostics and the state's shapes."""
        v = update.validation
        lines = v.lines()
        cmd = self.model.checker.command()
        if lines:
            warnings = [d for d in v.diagnostics if d not in v.errors]
            counts = ", ".join(
                c for c in (_counted(v.errors, "error"), _counted(warnings, "warning")) if c
            )
            # plain text, not code: a long line wraps instead of widening the panel past its edge
            body = "\n".join(f"- {_md_text(self._short(line))}" for line in lines)
            text = f"**{counts}**, as {_md_text(self._short(cmd))} prints them:\n\n{body}"
        else:
            text = f"valid: {_md_text(self._short(cmd))} reports no problems"
        if update.problems:
            text += "\n\nnot drawn:\n" + "\n".join(f"- {p}" for p in update.problems)
        if self.validation_md.content != text:  # each change is a message to the page
            self.validation_md.content = text
        label = "Save" + (" *" if self.model.file.dirty else "")
        if self.save_button.label != label:
            self.save_button.label = label
        if v.ok and self.confirm_button.visible:
            self.confirm_button.visible = False
        self._draw(update.shapes)
        self._gizmo_from_model()

    def _draw(self, shapes: tuple[Shape, ...]) -> None:
        sc = self.server.scene
        names = set()
        drawn: dict[str, tuple[Any, ...]] = {}
        # labels near one point step apart, clear of the frames' labels too (base frame)
        anchors = [
            s.vertices[0] if s.faces is not None or len(s.vertices) >= 2 else s.pose[:3, 3]
            for s in shapes
        ]
        spots = spread_labels(anchors, list(self._frame_labels))
        self.label_spots = {
            k: v for k, v in self.label_spots.items() if k.startswith("/frames/")
        } | {f"/preview/{s.name}/label": spot for s, spot in zip(shapes, spots, strict=True)}
        for s, spot in zip(shapes, spots, strict=True):
            name = f"/preview/{s.name}"
            label = f"{name}/label"
            names |= {name, label}
            # a label is a child of its shape's node: meshes and lines are drawn in the base
            # frame (their node at the origin), a frame at its pose
            framed = not (s.faces is not None or len(s.vertices) >= 2)
            at = (se3.inverse(s.pose) @ np.append(spot, 1.0))[:3] if framed else spot
            key = (
                s.kind, s.label, s.color, s.opacity, s.vertices.tobytes(), s.pose.tobytes(),
                spot.tobytes(),
            )  # fmt: skip
            drawn[name] = key
            if self._drawn.get(name) == key:  # unchanged: not sent again
                continue
            if s.kind == "arrow":
                sc.add_arrows(
                    name,
                    s.vertices[None, :, :],
                    s.color,
                    shaft_radius=0.004,
                    head_radius=0.01,
                    head_length=0.02,
                )
            elif s.faces is None and len(s.vertices) >= 2:
                seg = np.stack([s.vertices[:-1], s.vertices[1:]], axis=1)
                sc.add_line_segments(name, seg, s.color, thickness=0.006)
            elif s.faces is not None:
                sc.add_mesh_simple(
                    name,
                    s.vertices.astype(np.float32),
                    s.faces.astype(np.uint32),
                    color=s.color,
                    opacity=s.opacity,
                    side="double",
                )
            else:
                sc.add_frame(
                    name,
                    axes_length=0.1,
                    axes_radius=0.004,
                    position=s.pose[:3, 3],
                    wxyz=_wxyz(s.pose),
                )
            sc.add_label(label, s.label, position=tuple(at))
        for stale in self._shape_names - names:
            with contextlib.suppress(Exception):
                sc.remove_by_name(stale)
        self._shape_names = names
        self._drawn = drawn

    def _draw_frames(self) -> None:
        """The bound objects' frames (named, with axes) and their grasps as ghost hands."""
        m, sc = self.model, self.server.scene
        for node in ("/frames", "/grasps"):  # those of an earlier version of the file
            sc.remove_by_name(node)
        if m.ctx is None or m.x_command is None:
            return
        sc.add_frame("/frames", show_axes=False)  # parents: removed with their children
        sc.add_frame("/grasps", show_axes=False)
        # frames at one point (a handle's grasp, push and slide frames) get one label naming
        # them all, a little above the point: one label each overlapped until unreadable
        spots: dict[tuple[int, ...], tuple[Array, list[str]]] = {}
        for name, pose in frames_preview(m.ctx, m.x_command):
            node = f"/frames/{name.replace('.', '/')}"
            if name in m.ctx.robot and name not in {"base", "mouth", "arm_base"}:
                continue
            sc.add_frame(
                f"{node}_frame",
                axes_length=0.06,
                axes_radius=0.003,
                position=pose[:3, 3],
                wxyz=_wxyz(pose),
            )
            spot = tuple(round(float(v) * 100) for v in pose[:3, 3])
            spots.setdefault(spot, (pose[:3, 3], []))[1].append(name)
        up = np.array([0.0, 0.0, 0.03])
        self._frame_labels = spread_labels([np.asarray(at) + up for at, _ in spots.values()])
        self.label_spots = {
            k: v for k, v in self.label_spots.items() if not k.startswith("/frames/")
        } | {f"/frames/label_{i}": at for i, at in enumerate(self._frame_labels)}
        for i, ((_, names), where) in enumerate(
            zip(spots.values(), self._frame_labels, strict=True)
        ):
            sc.add_label(f"/frames/label_{i}", ", ".join(names), position=tuple(where))
        rl = m.validation.resolved
        from sctkit.compile.artefacts import object_json

        for binding in m.ctx.objects:
            inst = m.ctx.frames.get(binding, {})
            obj_name = {"object": m.object}.get(binding)
            if obj_name is None or obj_name not in rl.objects:
                continue
            data = object_json(rl.objects[obj_name])
            pose = m.ctx.object_pose(binding, m.x_command)
            for gname, grasp in (data.get("grasps") or {}).items():
                offset = inst.get(str(grasp.get("frame")))
                if offset is None:
                    continue
                g = pose @ offset
                node = f"/grasps/{binding}_{gname}"
                sc.add_frame(node, show_axes=False, position=g[:3, 3], wxyz=_wxyz(g))
                self._ghost_hand(f"{node}/hand", (180, 180, 255))

    def _draw_scene(self) -> None:
        """The robot on its wheelchair and the world, from the MuJoCo scene (lazily)."""
        try:
            import mujoco

            from sctkit.runtime.library import RuntimeLibrary
            from sctkit.runtime.world_state import WorldState
            from sctkit.sim.scene import build_scene

            try:
                lib = RuntimeLibrary.from_resolved(self.model.validation.resolved)
            except Exception:
                lib = RuntimeLibrary.bundled()
            world = WorldState.from_world(lib, self.model.world or next(iter(lib.worlds)))
            built = build_scene(lib, world)
            mdl, data = built.model, built.make_data("home")
            mujoco.mj_forward(mdl, data)
        except Exception as exc:
            self.log(f"sct edit: robot and world not drawn: {type(exc).__name__}: {exc}")
            return
        draw_geoms(
            self.server.scene,
            mdl,
            data,
            "/scene",
            lambda line: self.log(f"sct edit: {line}"),
            self._closed.is_set,
        )

    # --- the gizmo and the virtual input -------------------------------------------------------

    def _gizmo_from_model(self) -> None:
        x = self.model.x_command
        if x is None:
            return
        if self._gizmo_at is None or not np.array_equal(self._gizmo_at, x):
            self._gizmo_at = np.array(x)
            self.gizmo.position = x[:3, 3]
            self.gizmo.wxyz = _wxyz(x)
        self._show_constrained()

    def _show_constrained(self) -> None:
        c = self.model.constrained()
        if c is None:
            self.constrained_frame.visible = False
            self._constrained_at = None
            return
        if self._constrained_at is None or not np.array_equal(self._constrained_at, c):
            self._constrained_at = np.array(c)
            self.constrained_frame.visible = True
            self.constrained_frame.position = c[:3, 3]
            self.constrained_frame.wxyz = _wxyz(c)

    def _gizmo_moved(self) -> None:
        with self.lock:
            self.model.x_command = se3.make(
                np.asarray(self.gizmo.position), np.asarray(self.gizmo.wxyz)
            )
            self._show_constrained()
            # the input mappings' arrows start at the commanded pose: they follow the gizmo
            # (_draw sends only the shapes that changed)
            shapes, _ = self.model.preview()
            self._draw(tuple(shapes))

    def _reset_pose(self) -> None:
        with self.lock:
            if self.model.fsm is not None:
                self.model.x_command = self.model._start_pose(self.model.fsm)
            for slider in self.u_sliders:
                cast(Any, slider).value = 0.0
            self._gizmo_from_model()

    def _input_loop(self) -> None:
        period = 1.0 / INPUT_RATE_HZ
        ticks, noticed = 0, None
        while not self._closed.wait(period):
            ticks += 1
            if ticks % int(INPUT_RATE_HZ) == 0:  # every second: did the file change on disk?
                why = self.model.file.changed_on_disk()  # reads and hashes the file
                if why is not None and why != noticed:
                    self._disk_changed(why)  # a reload makes the file the opened one again
                    why = None if not self.model.file.dirty and why != "was deleted" else why
                noticed = why
            u = np.array([s.value for s in self.u_sliders], dtype=float)
            if not np.any(np.abs(u) > 1e-9):
                continue
            with self.lock:
                if self.model.step_input(u, period) is not None:
                    self._gizmo_from_model()

    def _disk_changed(self, why: str) -> None:
        """The file changed on disk: with no unsaved edit, read it again and show what its
        check says; with edits, keep them and show the disk's state beside them."""
        name = self.model.file.path.name
        if why == "was deleted":
            self._status(
                f"{name} was deleted: your edits are kept; Save writes them to {name}.conflict"
            )
            return
        if not self.model.file.dirty:
            self._reload(f"{name} changed on disk: read again")
            return
        try:
            text = self.model.file.path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            self._status(f"{name} changed on disk and cannot be read ({exc}); edits kept")
            return
        disk = self.model.checker.check(text)
        state = "is valid" if disk.ok else f"has {_counted(disk.errors, 'error')}"
        self._status(
            f"{name} changed on disk, where it now {state}; your unsaved edits are kept (Save "
            f"would write them to {name}.conflict); Reload from disk takes the disk's version"
        )

    # --- saving -----------------------------------------------------------------------------

    def _save(self, *, confirm: bool) -> None:
        with self.lock:
            m = self.model
            try:
                result = m.file.save(valid=m.validation.ok, confirm_invalid=confirm)
            except SaveError as exc:
                self.confirm_button.visible = not m.validation.ok and not confirm
                self._status(f"not saved: {exc}")
                return
            self.confirm_button.visible = False
            kept = (
                f"; the previous valid version is kept in {result.kept_valid.name}"
                if result.kept_valid
                else ""
            )
            self._status(f"saved {result.path.name} at {time.strftime('%H:%M:%S')}{kept}")
            self.save_button.label = "Save"

    def _reload(self, said: str | None = None) -> None:
        with self.lock:
            try:
                self.model.file.reload()
            except SaveError as exc:
                self._status(f"not reloaded: {exc}; the edits are kept")
                return
            update = self.model.revalidate()
            self.model.file.disk_valid = update.validation.ok
            states = self.model.states()
            if states:
                self.state_dropdown.options = tuple(states)
                if self.model.state not in states:
                    self.model.state = states[0]
                cast(Any, self.state_dropdown).value = self.model.state
            self._rebuild_parameters()
            self.header_md.content = self._header()
            self._draw_frames()  # a file that did not compile at first may now
            self.apply(self.model._update())
            v = self.model.validation
            verdict = "valid" if v.ok else _counted(v.errors, "error")
            self._status(f"{said or f'reloaded {self.model.file.path.name} from disk'} ({verdict})")
