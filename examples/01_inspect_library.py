"""01 — Inspect the bundled library.

Shows how to load and check the bundled library, walk the class hierarchy, read a resolved
object with the file and line each of its values came from, and see which templates each
object gets through its class (polymorphism, §2.4.1).

Run: ``python examples/01_inspect_library.py``
"""

from __future__ import annotations

import sctkit


def main() -> None:
    result = sctkit.check()  # no paths: the bundled library
    rl = result.resolved
    print(f"library at {rl.library.root}: {len(rl.classes)} classes, {len(rl.objects)} objects,")
    print(f"{len(rl.templates)} templates, {len(rl.predicates)} predicates; clean: {result.ok}")

    mug = rl.objects["red_mug"]
    print(f"\nred_mug is a {' -> '.join(mug.lineage)}")
    for name, frame in sorted(mug.frames.items()):
        print(f"  frame {name:<12} {frame.value}  (from {frame.owner}, {frame.mark})")
    for name, attr in sorted(mug.attributes.items()):
        print(f"  attribute {name:<8} {attr.value!r:<10} (from {attr.owner})")

    print("\ntemplates each object gets:")
    for name, obj in sorted(rl.objects.items()):
        print(f"  {name:<15} {', '.join(obj.task_names) or '-'}")


if __name__ == "__main__":
    main()
