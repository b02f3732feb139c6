"""sctkit: author, validate, compile and run Shared Control Templates for assistive robots.

The public API is what this module re-exports; everything else is internal and may change.

>>> import sctkit
>>> result = sctkit.check()          # the bundled library
>>> result.ok
True
"""

import os as _os

# MuJoCo picks its OpenGL platform when first imported, by whatever module imports it first:
# offscreen (the perception's camera) without a display, unless the user chose another
_os.environ.setdefault("MUJOCO_GL", "egl")

from sctkit.compile.artefacts import compile_library as compile_library
from sctkit.compile.artefacts import domain_text as domain_text
from sctkit.compile.artefacts import problem_text as problem_text
from sctkit.compile.artefacts import write_artefacts as write_artefacts
from sctkit.dsl.check import CheckResult as CheckResult
from sctkit.dsl.check import check as check
from sctkit.dsl.diagnostics import Diagnostic as Diagnostic
from sctkit.dsl.diagnostics import Mark as Mark
from sctkit.dsl.diagnostics import Report as Report
from sctkit.dsl.diagnostics import Severity as Severity
from sctkit.dsl.inheritance import ResolvedObject as ResolvedObject
from sctkit.dsl.library import bundled_root as bundled_root
from sctkit.dsl.semantics import ResolvedLibrary as ResolvedLibrary
from sctkit.dsl.templates import instantiate as instantiate
from sctkit.errors import DslError as DslError
from sctkit.errors import SctError as SctError
from sctkit.errors import UsageError as UsageError

__version__ = "0.1.0"
