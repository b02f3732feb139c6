"""``sct run --gui``: the tablet view of §2.1.2 (Fig. 5) beside the simulation (docs/editor.md).

:class:`~sctkit.gui.tablet.TabletModel` is the view's content and navigation (no GUI);
:class:`~sctkit.gui.tablet.TabletServer` serves it with viser (imported there only);
:class:`~sctkit.gui.person.TabletUser` is a simulated person who selects a task on it with the
2-DoF + trigger input.
"""

from sctkit.gui.person import TabletUser as TabletUser
from sctkit.gui.tablet import TabletModel as TabletModel
from sctkit.gui.tablet import TabletServer as TabletServer

__all__ = ["TabletModel", "TabletServer", "TabletUser"]
