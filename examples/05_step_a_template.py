"""05 — Step a template without physics: the SCT interpreter and a scripted user (§2.6).

Starts ``pick`` for the red mug in the kitchen and lets a scripted user drive it: at each
30 Hz step the user picks the input that brings the EE closest to the next transition's
threshold, through the state's own input mappings and active constraints, and the scripted
sensors report what fires the rest (time of flight, hand closed, trigger). Prints the states
entered, the EE path length, and the world state's new facts.

Run: ``python examples/05_step_a_template.py``
"""

from __future__ import annotations

import numpy as np

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.scripted import ScriptedUser
from sctkit.runtime.world_state import WorldState
from sctkit.testing import start_scripted


def main() -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    before = set(world.facts)
    run = start_scripted(lib, "pick", "red_mug", world)
    user = ScriptedUser(run.interpreter)
    path, last = 0.0, run.interpreter.x[:3, 3].copy()
    steps = 0
    while not run.finished and steps < 3000:
        step = run.step(*user.command())
        steps += 1
        path += float(np.linalg.norm(step.x[:3, 3] - last))
        last = step.x[:3, 3].copy()
        if step.entered:
            print(f"t = {steps / 30:5.2f} s: entered '{step.entered}'")
    print(f"finished: {run.finished} after {steps} steps; EE path {path:.3f} m")
    print("new facts:", sorted(" ".join(f) for f in world.facts - before))
    print("gone:", sorted(" ".join(f) for f in before - world.facts))


if __name__ == "__main__":
    main()
