"""Names the DSL refuses: the reserved words of PDDL and of unified-planning's PDDL writer.

Shared by the checks of :mod:`sctkit.dsl` and the writer :mod:`sctkit.compile.pddl`, which
import nothing of each other.

Templates become PDDL actions, predicates PDDL predicates, world instances PDDL objects and
the vocabulary and worlds PDDL domains and problems; a name that is a PDDL keyword or a
built-in type would be written as that keyword (or renamed by unified-planning, so that the
plan no longer names the template). :func:`sctkit.dsl.semantics.check_library` refuses them
at the line where they are defined (E-reserved).
"""

from __future__ import annotations

__all__ = ["RESERVED"]

RESERVED = frozenset(
    """
    object number either define domain requirements types constants predicates problem action
    parameters precondition effect and forall or not imply exists increase decrease derived
    objects init goal when metric minimize maximize strips typing equality fluents adl
    contingent time duration condition at over start end all constraints preferences
    preference always sometime within process event
    """.split()  # noqa: SIM905 (a list literal would take a line a word)
)
"""PDDL's built-in types and the keywords unified-planning's writer avoids (its
GENERAL_PDDL_KEYWORDS and the temporal, PDDL3 and PDDL+ ones), less those with a hyphen:
sctkit names have none."""
