"""The sEMG interface of §2.1.1 (Fig. 3) and the hybrid joystick + sEMG interface (Fig. 4).

Signals (:mod:`~sctkit.emg.signals`) → session files (:mod:`~sctkit.emg.session`) → bias
removal and Hudgins features (:mod:`~sctkit.emg.features`) → training
(:mod:`~sctkit.emg.training`) → the decoder (:mod:`~sctkit.emg.decoder`) → figures
(:mod:`~sctkit.emg.metrics`); :mod:`~sctkit.emg.source` puts it in front of a simulated user.
See docs/emg.md. Importing this package needs numpy only; scipy and scikit-learn load when
signals are generated or a decoder is trained. It never imports MuJoCo or pinocchio.
"""

from sctkit.emg.decoder import Decoder as Decoder
from sctkit.emg.features import OnlineFeatures as OnlineFeatures
from sctkit.emg.features import direct_features as direct_features
from sctkit.emg.metrics import Evaluation as Evaluation
from sctkit.emg.metrics import evaluate as evaluate
from sctkit.emg.session import Session as Session
from sctkit.emg.session import read_session as read_session
from sctkit.emg.session import write_session as write_session
from sctkit.emg.signals import Person as Person
from sctkit.emg.signals import SyntheticSource as SyntheticSource
from sctkit.emg.signals import free_session as free_session
from sctkit.emg.signals import training_session as training_session
from sctkit.emg.source import SemgInterface as SemgInterface
from sctkit.emg.source import SemgUser as SemgUser
from sctkit.emg.training import TrainingError as TrainingError
from sctkit.emg.training import train as train

__all__ = [
    "Decoder",
    "Evaluation",
    "OnlineFeatures",
    "Person",
    "SemgInterface",
    "SemgUser",
    "Session",
    "SyntheticSource",
    "TrainingError",
    "direct_features",
    "evaluate",
    "free_session",
    "read_session",
    "train",
    "training_session",
    "write_session",
]
