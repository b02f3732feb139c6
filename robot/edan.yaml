# yaml-language-server: $schema=../schemas/robot.schema.json
# Robot EDAN: the frames, sensors, hand commands and elbow targets templates may name (§2, §2.3).
robot: edan
doc: >-
  EDAN: a power wheelchair with an 8-axis DLR LWR III on its right side and a DLR-Clash hand.
  Positions are in the base frame C (Fig. 6): the centre of the wheelchair on the floor, x
  forward, y to the user's left, z up.
frames:
  base:
    xyz: [0, 0, 0]
    doc: Wheelchair frame C; 'base' mappings displace the EE in it (§2.6.1).
  world:
    doc: Static world frame (F in Fig. 6); the base moves in it with the wheelchair odometry.
  arm_base:
    xyz: [0.20, -0.32, 0.70]
    doc: Manipulator base W; the whole-body boundaries x_min, r_x, y_min, y_max are in it (§2.3.2).
  ee:
    doc: >-
      End effector E, the palm centre of the hand (moves): x out of the palm (the approach
      direction), z upward in a side grasp, the thumb on +y (the fingers close in the x-y
      plane, around an upright object); grasp frames give this pose.
  elbow:
    doc: The elbow of the arm (moves), held in the null space towards an elbow target (§2.3.1).
  forearm:
    doc: The middle of the forearm link (moves); the workspace boundaries keep it out (§2.3.3).
  wrist:
    doc: The wrist, on the a6 axis (moves); the workspace boundaries keep it out (§2.3.3).
  camera:
    xyz: [0.10, -0.20, 1.35]
    rpy: [0, 35deg, 0]
    doc: RGB-D camera K on its mast, looking forward and 35deg down (§2.4).
  mouth:
    xyz: [0.14, 0, 1.12]
    doc: >-
      The user's mouth region, x pointing forward out of the face; drinking brings the rim here
      and the virtual workspace keeps the arm out of the face (§2.3.3). A seated adult leaning
      a little forward: 0.6 m above the seat (0.51 m), 0.4 m ahead of the backrest.
  mouth_facing:
    xyz: [0.14, 0, 1.12]
    rpy: [0, 0, 180deg]
    doc: >-
      The mouth frame turned 180deg about z, x into the face. A held mug turned to it is held
      from its far side, the hand in front of it, as a cup is handed to someone: the arm on the
      user's right cannot reach beside the face, which is 0.35 m from its shoulder.
sensors:
  tof:
    kind: length
    doc: Time-of-flight distance sensor in the palm, along EE x; sees an object between the fingers.
  ee_force:
    kind: force
    doc: External force at the EE, from the joint torque sensors (the spec's force events).
  ee_torque:
    kind: torque
    doc: External torque at the EE, from the joint torque sensors.
  hand_closure:
    kind: ratio
    doc: Closure of the hand's grasp synergy, 0 (open) to 1 (closed).
  ee_lag:
    kind: length
    doc: >-
      How far the measured EE is from the pose the template commands (X_sct, its position):
      below a centimetre once the hand has got where a state's constraints put it.
hand:
  commands: [open, close, hold]
  max_force: 22N   # the synergy's 6 N m (edan.xml) over three 9 cm fingers
  doc: >-
    One grasp synergy: open it, close it (to a grasp's closure and force when one is named),
    or hold the current closure while carrying.
elbow_targets:
  outward:
    xyz: [0.15, -0.70, 1.00]
    doc: Elbow out to the right, away from the user and the object, for manipulation.
  compact:
    xyz: [0.05, -0.36, 0.95]
    doc: Elbow tucked in within the wheelchair's width, to pass through doors (§2.3.1).
parts:
  hand:
    bodies: [hand]
    doc: The palm and the three fingers, what works at an object (grasps, pushes, holds).
  arm:
    bodies: [arm_base]
    doc: The arm from its base on the chair to the hand, the hand included.
