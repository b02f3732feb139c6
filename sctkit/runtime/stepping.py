"""``sct step``: the SCT interpreter alone over an input file, a row at a time (no physics).

:class:`StepStream` reads the input file as a stream (:func:`~sctkit.runtime.input_file.iter_rows`),
steps the interpreter once per row (``dt`` from the rows' times) and gives the output CSV a line
at a time: memory stays flat whatever the file's length. The EE starts 15 cm back from the
task's target, or holding the object for tasks that need it held
(:func:`~sctkit.runtime.staging.start_scripted`).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from sctkit.runtime import se3
from sctkit.runtime.input_file import iter_rows
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.staging import start_scripted
from sctkit.runtime.world_state import WorldState

__all__ = ["HEADER", "StepStream"]

HEADER = "t,state,entered,x,y,z,qw,qx,qy,qz,problems\n"
"""The output's header (X_sct's position and orientation in the base frame, after each row)."""


class StepStream:
    """One ``sct step`` run: a template for an object in a world, over an input file.

    Raises:
        UsageError: An unknown template, object or world (when made).
    """

    def __init__(
        self, lib: RuntimeLibrary, template: str, obj: str, world: str, input_file: Path
    ) -> None:
        ws = WorldState.from_world(lib, world)
        fsm = lib.fsm(template, ws.object(obj).object)
        self.run = start_scripted(lib, template, obj, ws)
        joints = {
            b
            for b, inst in self.run.bindings.items()
            if lib.objects[ws.object(inst).object].get("joint")
        }
        self.rows = iter_rows(
            input_file, int(fsm["inputs"]), sensors=lib.robot_sensors, joints=joints
        )

    def lines(self) -> Iterator[str]:
        """The header, then one line per input row.

        Raises:
            InputFileError: At the first bad row (the lines before it were given).
        """
        yield HEADER
        run, it = self.run, self.run.interpreter
        previous: float | None = None
        for row in self.rows:
            if previous is not None:
                it.dt = row.t - previous
            previous = row.t
            st = run.step(row.u, row.readings)
            m = st.x[:3].tolist()  # Python floats format faster than numpy scalars
            w, qx, qy, qz = se3.quat_floats(m)
            yield (
                f"{row.t:.6g},{st.state},{st.entered or ''},{m[0][3]:.9g},{m[1][3]:.9g},"
                f"{m[2][3]:.9g},{w:.9g},{qx:.9g},{qy:.9g},{qz:.9g},{'; '.join(st.problems)}\n"
            )
