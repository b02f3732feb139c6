# yaml-language-server: $schema=../schemas/boundaries.schema.json
# The virtual workspace around EDAN's user (§2.3.3), read by sctkit/control/workspace.py.
boundaries: edan
doc: >-
  Zones the arm's EE and elbow shall not enter, in the chair frame C (x forward, y left, z up,
  on the floor under the seat's centre; the seat's top at 0.51 m, the backrest's front at
  x = -0.23 m): the seated person's head, torso, upper arms, forearms on the armrests, thighs
  and shins, and the space behind the backrest. The head is open only through the mouth gate,
  which a drinking state opens.
source: >-
  Segment lengths as fractions of stature (Drillis and Contini, in D. A. Winter, Biomechanics
  and Motor Control of Human Movement, 4th ed., 2009, Fig. 4.1) for a stature of 1.75 m (a
  50th-percentile adult man): upper arm 0.186 H = 0.33 m, forearm 0.146 H = 0.26 m, thigh
  0.245 H = 0.43 m, shank 0.246 H = 0.43 m, shoulder width 0.259 H = 0.45 m, head 0.130 H =
  0.23 m chin to crown; placed on the robot file's mouth frame (0.14, 0, 1.12) and the seat.
points: [ee, elbow]
zones:
  head:
    doc: Chin to crown 0.23 m; the mouth frame is on its front.
    sphere: {centre: [0.05, 0, 1.17], radius: 12cm}
  torso:
    doc: Seat to shoulders, 0.23 m deep.
    cylinder: {from: [-0.10, 0, 0.51], to: [-0.10, 0, 1.00], radius: 16cm}
  upper_arm_left:
    cylinder: {from: [-0.10, 0.22, 0.98], to: [-0.06, 0.26, 0.70], radius: 5cm}
  upper_arm_right:
    cylinder: {from: [-0.10, -0.22, 0.98], to: [-0.06, -0.26, 0.70], radius: 5cm}
  forearm_left:
    doc: On the armrest, elbow to wrist.
    cylinder: {from: [-0.06, 0.26, 0.72], to: [0.20, 0.26, 0.72], radius: 4.5cm}
  forearm_right:
    cylinder: {from: [-0.06, -0.26, 0.72], to: [0.20, -0.26, 0.72], radius: 4.5cm}
  thigh_left:
    cylinder: {from: [-0.10, 0.10, 0.59], to: [0.33, 0.10, 0.59], radius: 8cm}
  thigh_right:
    cylinder: {from: [-0.10, -0.10, 0.59], to: [0.33, -0.10, 0.59], radius: 8cm}
  shin_left:
    cylinder: {from: [0.33, 0.10, 0.57], to: [0.40, 0.10, 0.13], radius: 6cm}
  shin_right:
    cylinder: {from: [0.33, -0.10, 0.57], to: [0.40, -0.10, 0.13], radius: 6cm}
  behind_backrest:
    doc: Nothing of the arm behind the backrest's front.
    plane: {point: [-0.23, 0, 0], normal: [1, 0, 0]}
gates:
  mouth:
    doc: Drinking brings the rim to the lips; the rest of the body stays closed.
    opens: [head]
