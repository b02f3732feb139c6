"""A command started for a test that sends it Ctrl-C."""

from __future__ import annotations

import signal
import subprocess
from collections.abc import Sequence
from typing import Any


def interruptible(cmd: Sequence[str], **kwargs: Any) -> subprocess.Popen[str]:
    """``cmd`` with its output piped, as text, and SIGINT at its default, as at a terminal: a
    suite started in the background (``cmd &``, no job control) passes SIGINT on ignored, and
    Python then installs no KeyboardInterrupt handler."""
    return subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        **kwargs,
    )
