"""The MuJoCo plant: the robot model, later the scene assembly, stepping and sensors (§2.3).

Importing a module of this package imports mujoco; ``sctkit.dsl`` and ``sctkit.compile`` never do.
"""
