"""``sct edit``: the template editor with a live 3D preview of constraints (docs/editor.md).

:mod:`sctkit.edit.document` keeps the file (round trip, atomic and conflict-safe saves),
:mod:`sctkit.edit.validation` checks the edited text as ``sct validate`` does,
:mod:`sctkit.edit.preview` turns a compiled state into shapes (no GUI), :mod:`sctkit.edit.model`
ties them together, and :mod:`sctkit.edit.server` serves them with viser (imported only there).
"""

from sctkit.edit.document import EditedFile as EditedFile
from sctkit.edit.document import SaveError as SaveError
from sctkit.edit.model import EditorModel as EditorModel
from sctkit.edit.preview import Shape as Shape
from sctkit.edit.preview import state_preview as state_preview

__all__ = ["EditedFile", "EditorModel", "SaveError", "Shape", "state_preview"]
