"""Perception: a simulated RGB-D camera, detection, localization and anchoring (§2.4)."""
