"""The 3D Fitts' law test of the spec's §1.3 (Fig. 2), through direct control in simulation.

- :mod:`~sctkit.fitts.layout`: the 32 goals at the table's four distances, ``ID``, the z bins;
- :mod:`~sctkit.fitts.analysis`: the table per distance, the index of performance, the fit;
- :mod:`~sctkit.fitts.interface`: joystick, sEMG or hybrid between the person and the robot;
- :mod:`~sctkit.fitts.trial`: the closed loop on the simulated robot (imports MuJoCo);
- :mod:`~sctkit.fitts.figure`: ``fitts.png`` (imports matplotlib).

This package imports neither MuJoCo nor matplotlib: :mod:`~sctkit.fitts.trial` and
:mod:`~sctkit.fitts.figure` are imported by name where they are needed.
"""

from sctkit.fitts.analysis import DistanceRow as DistanceRow
from sctkit.fitts.analysis import FittsSummary as FittsSummary
from sctkit.fitts.analysis import GoalResult as GoalResult
from sctkit.fitts.analysis import Regression as Regression
from sctkit.fitts.analysis import summarize as summarize
from sctkit.fitts.interface import INTERFACES as INTERFACES
from sctkit.fitts.interface import Interface as Interface
from sctkit.fitts.interface import Joystick as Joystick
from sctkit.fitts.interface import make_interface as make_interface
from sctkit.fitts.layout import CENTRE as CENTRE
from sctkit.fitts.layout import DEFAULT_WIDTH as DEFAULT_WIDTH
from sctkit.fitts.layout import DISTANCES as DISTANCES
from sctkit.fitts.layout import SPEC_TABLE as SPEC_TABLE
from sctkit.fitts.layout import Goal as Goal
from sctkit.fitts.layout import fitts_layout as fitts_layout
from sctkit.fitts.layout import index_of_difficulty as index_of_difficulty
from sctkit.fitts.layout import split_by_z as split_by_z
