# yaml-language-server: $schema=../schemas/perception.schema.json
# Parameters of the world modeling pipeline (§2.4), read by sctkit/perception/parameters.py:
# the anchoring process (§2.4.4) and the chair's wheel odometry with its error model.
# Lengths in m (or with cm, mm), times in s (or with ms).
perception: edan
anchoring:
  # No two anchors nearer than this: a detection this near an anchor is that anchor.
  min_distance: 6cm
  # A detection this near an anchor of its category moves it (drift, a nudged object).
  match_distance: 15cm
  # Two categories at one pose within this time: one is kept (arbitration).
  arbitration_window: 2s
  # Arbitration weighs the detections of the last detection_window by their pose quality.
  detection_window: 5s
  # Not perceived (in view, not occluded) for this long and in no task: deleted.
  forget_after: 5s
  # Pose quality = fitness * score * exp(-rmse / rmse_scale).
  rmse_scale: 1cm
  # A new object is created once seen this many times within detection_window.
  confirm: 2
odometry:
  ticks_per_rev: 4096
  # Calibration errors (relative bounds) and slip noise (relative std of a tick's travel).
  radius_error: 0.005
  track_error: 0.005
  slip: 0.02
  seed: 0
  # The heading from a yaw gyro (MEMS, calibrated): bias (rad/s) and rate noise (rad/s/sqrt(Hz)).
  gyro: true
  gyro_bias: 5.0e-5
  gyro_noise: 1.0e-4
