# yaml-language-server: $schema=../schemas/boundaries.schema.json
# The virtual workspace around EDAN's user (§2.3.3), read by sctkit/control/workspace.py.
boundaries: edan
doc: >-
  The seated person and the zones the arm's EE, elbow and wrist shall not enter, in the chair
  frame C (x forward, y left, z up, on the floor under the seat's centre; the seat's top at
  0.51 m, the backrest's front at x = -0.23 m): the person's head, torso, upper arms, forearms
  on the armrests, thighs and shins, and the space behind the backrest. The head is open only
  through the mouth gate, which a drinking state opens.
source: >-
  Segment lengths as fractions of stature (Drillis and Contini, in D. A. Winter, Biomechanics
  and Motor Control of Human Movement, 4th ed., 2009, Fig. 4.1) for a stature of 1.75 m (a
  50th-percentile adult man): upper arm 0.186 H = 0.33 m, forearm 0.146 H = 0.26 m, thigh
  0.245 H = 0.43 m, shank 0.246 H = 0.43 m, shoulder width 0.259 H = 0.45 m, head 0.130 H =
  0.23 m chin to crown; placed on the robot file's mouth frame (0.14, 0, 1.12) and the seat.
points:
  # The robot's points kept out, each with the radius of the part of the robot around it.
  ee: 12cm     # the palm's centre: the hand and its fingers reach 12 cm from it
  elbow: 8cm   # the elbow's link capsules
  forearm: 7cm # the forearm link's middle
  wrist: 7cm   # the wrist (a6): the forearm's far end
margin: 2cm
person:
  doc: >-
    A seated adult, built in the scene as capsules on the chair (contacts with the robot are
    safety events); each segment is also a zone that keeps every point its radius and the
    margin off the body. The head is placed so that the robot file's mouth frame is on its front.
  segments:
    head:
      doc: Head breadth and depth ~0.16 x 0.19 m; the mouth (0.14, 0, 1.12) on its surface.
      sphere: {centre: [0.05, 0, 1.15], radius: 9.5cm}
    torso:
      doc: Hips to shoulders against the backrest (front at x = -0.23), 0.26 m deep.
      capsule: {from: [-0.10, 0, 0.64], to: [-0.10, 0, 0.94], radius: 13cm}
    upper_arm_left:
      capsule: {from: [-0.10, 0.20, 0.97], to: [-0.06, 0.25, 0.72], radius: 4.5cm}
    upper_arm_right:
      capsule: {from: [-0.10, -0.20, 0.97], to: [-0.06, -0.25, 0.72], radius: 4.5cm}
    forearm_left:
      doc: On the armrest, elbow to wrist.
      capsule: {from: [-0.06, 0.25, 0.72], to: [0.18, 0.25, 0.72], radius: 4cm}
    forearm_right:
      capsule: {from: [-0.06, -0.25, 0.72], to: [0.18, -0.25, 0.72], radius: 4cm}
    thigh_left:
      capsule: {from: [-0.08, 0.10, 0.585], to: [0.33, 0.10, 0.585], radius: 7.5cm}
    thigh_right:
      capsule: {from: [-0.08, -0.10, 0.585], to: [0.33, -0.10, 0.585], radius: 7.5cm}
    shin_left:
      capsule: {from: [0.35, 0.10, 0.56], to: [0.40, 0.10, 0.16], radius: 5cm}
    shin_right:
      capsule: {from: [0.35, -0.10, 0.56], to: [0.40, -0.10, 0.16], radius: 5cm}
zones:
  behind_backrest:
    doc: >-
      Nothing of the arm behind the backrest at the person's back and neck: a column behind it,
      its front the backrest's front (x = -0.23), as wide as the backrest. Bounded, so that the
      hand may work beside the chair as it turns (a half-space behind the backrest's plane held
      the hand off a fridge handle beside the chair, 10 cm into its clearance).
    capsule: {from: [-0.35, 0, 0.55], to: [-0.35, 0, 1.25], radius: 12cm}
gates:
  mouth:
    doc: Drinking brings the rim to the lips; the rest of the body stays closed.
    opens: [head]
