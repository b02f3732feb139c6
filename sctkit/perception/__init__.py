"""World modelling (§2.4): a simulated RGB-D camera, detection, localization, anchoring and
odometry."""
