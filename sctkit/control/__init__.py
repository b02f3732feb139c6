"""The 1 kHz control layer (§2.3): kinematics (pinocchio), later the frame interpolator, the
whole-body impedance controller, virtual workspace boundaries and platform motion.

Importing a module of this package imports pinocchio (and mujoco for the joint map); ``sctkit.dsl``
and ``sctkit.compile`` never do.
"""
