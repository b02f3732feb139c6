# yaml-language-server: $schema=../schemas/controller.schema.json
# Parameters of the 1 kHz whole-body impedance controller (§2.3), loaded and validated by
# sctkit/control/gains.py. SI units: N/m, N m/rad, m, s. Stiffnesses are either a list of
# diagonal entries or a full symmetric positive definite matrix (list of rows).
controller: edan
impedance:
  # K_x: translational x y z (N/m), then rotational about x y z (N m/rad), world axes.
  stiffness: [800, 800, 800, 60, 60, 60]
  # ζ of the factorization damping design D_x = A ζ K1 + K1 ζ A (Λ = A A, K_x = K1 K1).
  damping_ratio: 1.0
  # A target older than this holds the current pose (watchdog).
  stale_after: 0.1
null_space:
  # K_e on the elbow position (N/m), translational only.
  stiffness: [100, 100, 100]
  damping_ratio: 1.0
  # Initial elbow target: a name of robot/edan.yaml's elbow_targets.
  elbow_target: outward
workspace:
  # Defaults of the virtual boundaries (§2.3.3); each boundary may override them. A person
  # pushing the hand at themselves squeezed the forearm 13 mm into its clearance at 20000 N/m
  # (the impedance's 800 N/m pulling the arm across several zones), 6.8 mm at 40000.
  stiffness: 40000.0
  damping: 200.0
platform:
  # Boundaries of Fig. 6, in W (m): [x_min, r_x], [y_min, y_max].
  x_min: 0.35
  r_x: 0.80
  y_min: -0.35
  y_max: 0.35
  # K_WB (N/m forward, N m/m rotational), admittance M_adm, D_adm (forward, rotation).
  stiffness: [300.0, 150.0]
  admittance_mass: [60.0, 10.0]
  admittance_damping: [300.0, 60.0]
  # PI loop on the wheel velocities: wheel torque = kp e + ki ∫e (N m s/rad, N m/rad).
  wheel_kp: 20.0
  wheel_ki: 100.0
  # Desired base velocity limits (m/s, rad/s).
  max_linear: 0.5
  max_angular: 0.8
  # The chair backs away by elbow_stiffness (N/rad) times how far the elbow is inside a
  # state's whole_body.elbow_margin of its joint limit (a source of tau_b besides h1).
  elbow_stiffness: 300.0
  # external_force: true makes the chair yield in whole-body mode to what pushes the hand
  # (tau_b^ext, §2.3.2, from the joint torques, low-passed) beyond external_deadband's forward
  # force (N) and yaw torque (N m). Not fed in: a held fixture's pull, and what pushes the hand
  # in a state with whole_body.yields: false (a push or touch of the task's own: close_drawer's
  # push, open_drawer's approach, open_door's line_up; docs/robot.md says what each did).
  external_force: true
  external_deadband: [20.0, 8.0]
