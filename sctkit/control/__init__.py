"""The 1 kHz control layer (§2.3): kinematics (pinocchio), the frame interpolator, the
whole-body impedance controller, virtual workspace boundaries and platform motion.

Importing a module of this package imports pinocchio (and mujoco for the joint map); ``sctkit.dsl``
and ``sctkit.compile`` never do.

It also limits the BLAS thread pool of the process to one thread (threadpoolctl): the
controller's matrices are 7×7, where threads never pay, and OpenBLAS threads spin-waiting on a
loaded machine made one ``J M⁻¹ Jᵀ`` cost 35 ms instead of 10 µs (measured here with two cores
and four busy processes). Set ``SCTKIT_BLAS_THREADS`` to keep another limit.
"""

import contextlib as _contextlib
import os as _os

from threadpoolctl import threadpool_limits as _threadpool_limits

with _contextlib.suppress(ImportError):  # load scipy's own OpenBLAS first, so it is limited too
    import scipy.linalg.lapack as _lapack  # noqa: F401

_threadpool_limits(limits=int(_os.environ.get("SCTKIT_BLAS_THREADS", "1")), user_api="blas")
