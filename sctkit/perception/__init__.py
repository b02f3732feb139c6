"""World modeling (§2.4): camera, detection, localization, anchoring, odometry."""
