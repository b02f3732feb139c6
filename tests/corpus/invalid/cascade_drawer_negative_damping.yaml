# expect: E-schema 32:76
# why: a copy of the drawer class with one mistake (a negative joint damping): that error alone, none cascading into the drawer templates.
class: _drawer
extends: _articulated
doc: >-
  A drawer. Origin at the bottom centre of the drawer body, x out of its front (the pull
  direction), z up; the front face is at x = 0.225.
attributes:
  width: 0.50
  height: 0.18
  depth: 0.45
  travel: 0.40        # m, full extension of the runners (= the joint range)
  mass: 4.0
  color: white
frames:
  # slide sits where the EE holds the closed handle, so the pull is a line through it
  slide: {xyz: [0.285, 0, 0.12], doc: Fixed pull line through the closed handle grasp; x out.}
  handle: {xyz: [0.285, 0, 0.12], rpy: [0, 0, 180deg]}
  # the open hand pushing: the handle grasp's pose turned a quarter turn about the approach
  # axis, thumb up, so the thumb and the fingers lie above and below the bar (their tips are
  # 7.1 cm off the palm's centre line, the bar's ends 6.6 cm: facing the grasp pose, they meet
  # the ends and slip behind them). Only its orientation is used: it stays at the closed pose.
  push: {xyz: [0.285, 0, 0.12], rpy: [90deg, 0, 180deg], doc: EE orientation of the open-hand push.}
  # open_drawer's grasp: the handle grasp moved 3 cm to the thumb's side (EE +y is drawer -y),
  # so the open thumb passes outside the bar's end and its standoff, not between the standoff
  # and the bar (closed there, the open hand was trapped on the bar: the standoff stopped the
  # thumb sliding off the end, the bar stopped it backing away; measured). The pull runs on
  # the slide's line through it.
  grasp_bar: {xyz: [0.285, -0.03, 0.12], rpy: [0, 0, 180deg], doc: Where the EE grasps the bar.}
  pull: {xyz: [0.285, -0.03, 0.12], doc: "The pull's line through the grasp, x out (as slide)."}
geometry: {box: {size: [0.45, 0.50, 0.18]}}
joint: {type: prismatic, frame: slide, axis: x, range: [0, 0.40], damping: -15.0}
tasks: [open_drawer, close_drawer]
