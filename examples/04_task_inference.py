"""04 — Task inference: which tasks are possible now, and why the others are not (§2.5).

Builds the kitchen's world state, places the EE near the red mug, and runs one inference
cycle: the offered tasks with their distances and constraint residuals, the task that would
start automatically, and for every task not offered the precondition that fails. Then the
mug is grasped (the world state changes) and the offer changes with it.

Run: ``python examples/04_task_inference.py``
"""

from __future__ import annotations

from sctkit.runtime import se3
from sctkit.runtime.inference import TaskInference
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState


def show(ti: TaskInference, x: se3.Array) -> None:
    result = ti.cycle(x)
    for status in sorted(result.statuses, key=lambda s: (not s.applicable, s.distance)):
        if status.applicable:
            print(f"  offered  {status.task.id:<40} {status.distance:.3f} m")
        else:
            print(f"  no       {status.task.id:<40} {'; '.join(status.why_not)}")
    print(f"  autostart: {result.autostart.id if result.autostart else 'none'}")


def main() -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    ti = TaskInference(lib, world)
    x = se3.make([0.7, -0.05, 0.8])  # the EE in the base frame, near the red mug
    print("hand free, mug on the table:")
    show(ti, x)
    world.apply("grasped red_mug edan_hand")
    world.apply("not free edan_hand")
    world.apply("not on red_mug table")
    print("\nafter grasping the mug:")
    show(ti, x)


if __name__ == "__main__":
    main()
