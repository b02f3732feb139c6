<!--
  EDAN, simulated: a rear-wheel-drive power wheelchair, a 7-DoF light-weight arm on its right
  side and a three-finger hand with one grasp synergy. Written by hand with primitives; the
  MuJoCo plant (sctkit/sim/model.py) and the pinocchio kinematics (sctkit/control/kinematics.py)
  both load THIS file: there is no second description of the robot.

  Frames (robot/edan.yaml names them, with positions in the base frame; a test keeps the two
  files in agreement):
    base      body "base" = frame C of the spec's Fig. 6: the centre of the wheelchair on the
              floor, x forward, y to the user's left, z up.
    arm_base  body "arm_base" = frame W, the manipulator base, axes parallel to C.
    ee        site "ee" = frame E, the palm centre: x out of the palm (the approach direction),
              z up in a side grasp, y = z × x (the thumb's side: the fingers close in x-y).
    elbow     site "elbow", on the elbow axis (joint a4).
    forearm, wrist  sites "forearm" (link5's middle) and "wrist" (on the a6 axis): points the
              workspace boundaries keep out (robot/boundaries.yaml).
    camera    site "camera", x the optical axis (35° down); camera "camera" looks along it
              (MuJoCo cameras look along their -z).
    mouth     site "mouth", the user's mouth region, x forward out of the face.
    mouth_facing site "mouth_facing", the mouth turned 180° about z (x into the face): how a
              held mug faces it while drinking.
    tof       site "tof" at the palm centre with z along EE x: the rangefinder looks along it.

  How the chair moves: the chair body has a free joint and stands on the floor on four wheels
  that touch it through frictional contacts. The two rear wheels are driven (motors on their
  hinges, ctrl = wheel torque in N m); the two front casters swivel freely about a vertical
  axis with 4 cm of trail and roll on their own hinges; two anti-tip rollers behind the rear
  wheels touch the floor only when the chair rears up. Planar motion, slip included, is
  whatever the wheel-floor friction makes of the wheel torques: a differential drive about the
  rear axle (x = -0.20 m in C, track 0.58 m, wheel radius 0.17 m), whose odometry comes from
  the two wheel velocities (sensors wheel_l_vel, wheel_r_vel). The floor plane below is part of
  this file so the robot can be simulated alone; a scene may replace it.

  Units: SI, angles in degrees in this file (compiler angle="degree"). Masses and inertias are
  given explicitly per body (inertiafromgeom="false"): the geoms carry no mass; the inertias
  are those of the primitives drawn (solid cylinders and boxes) with the masses of an
  iiwa 7 R800 class arm (links 0-7: 20.9 kg) and of a power wheelchair without its user (about
  120 kg).
-->
<mujoco model="edan">
  <compiler angle="degree" autolimits="true" inertiafromgeom="false"/>

  <!-- 1 kHz, the control rate of the spec (§2.3); implicitfast treats joint damping implicitly. -->
  <!-- Sleep: a free object at rest (the mug or bottle on the table, a closed drawer) leaves the
       collision and constraint passes until something awake touches it or a constraint ties
       it to an awake body; the kitchen's mj_step takes 60 us instead of 100 (robot trees,
       actuated, never sleep). -->
  <option timestep="0.001" integrator="implicitfast" gravity="0 0 -9.81">
    <flag sleep="enable"/>
  </option>

  <!-- No shadows: no shadow map (shadowsize 0) and no light casts one; a renderer pays about
       40 ms a frame for them. -->
  <visual>
    <quality shadowsize="0"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <default>
    <!-- Robot geoms collide with the world (contype 1 of default geoms) but never with each
         other: 2 & 1 = 0 both ways. -->
    <default class="robot">
      <geom contype="2" conaffinity="1" rgba="0.75 0.75 0.78 1"/>
      <site group="4" rgba="1 0.2 0.2 1" size="0.01"/>
      <!-- Arm joints: limited hinges, viscous joint friction, reflected rotor inertia. -->
      <default class="arm_joint">
        <joint type="hinge" limited="true" damping="0.5" armature="0.1"/>
        <default class="wrist_joint">
          <joint damping="0.2" armature="0.05"/>
        </default>
      </default>
      <default class="arm_link">
        <geom type="capsule" rgba="0.92 0.92 0.94 1"/>
      </default>
      <default class="chair">
        <geom type="box" rgba="0.18 0.2 0.24 1"/>
      </default>
      <default class="tyre">
        <geom type="cylinder" rgba="0.08 0.08 0.08 1" friction="1.0 0.01 0.001"/>
      </default>
      <default class="finger">
        <joint type="hinge" limited="true" range="0 70" damping="0.02" armature="0.0005"/>
        <geom type="capsule" size="0.011" rgba="0.3 0.3 0.32 1" friction="1.2 0.01 0.001"/>
      </default>
    </default>
    <!-- Purely visual geoms: no contacts. -->
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" size="0 0 0.05" rgba="0.55 0.55 0.5 1"/>

    <!-- ============================ The wheelchair (frame C) ============================ -->
    <!-- A free joint at the top level (MuJoCo allows free joints only there). The body frame
         is at the identity in the file, so that qpos of the free joint is the pose of C in the
         world for MuJoCo and pinocchio alike. -->
    <body name="base" childclass="robot">
      <freejoint name="floating_base"/>
      <!-- Frame, seat, batteries and motors: 110 kg, centre of mass low and behind C. -->
      <inertial pos="-0.05 0 0.30" mass="110" diaginertia="7.8 11.9 10.7"/>
      <geom name="chassis" class="chair" pos="-0.02 0 0.25" size="0.30 0.20 0.09"/>
      <geom name="seat" class="chair" pos="0 0 0.47" size="0.24 0.23 0.04" rgba="0.1 0.1 0.12 1"/>
      <geom name="backrest" class="chair" pos="-0.26 0 0.80" size="0.03 0.23 0.28"
            rgba="0.1 0.1 0.12 1"/>
      <geom name="armrest_left" class="chair" pos="0 0.27 0.66" size="0.20 0.03 0.02"/>
      <geom name="armrest_right" class="chair" pos="0 -0.27 0.66" size="0.20 0.03 0.02"/>
      <geom name="footrest" class="chair" pos="0.42 0 0.10" size="0.08 0.17 0.015"/>
      <!-- The arm's bracket, from the chassis up to W. -->
      <geom name="arm_bracket" class="chair" pos="0.20 -0.32 0.52" size="0.05 0.05 0.18"/>
      <!-- The camera mast, behind the backrest and over the user's right shoulder. -->
      <geom name="mast" type="capsule" fromto="-0.29 -0.20 0.60 -0.29 -0.20 1.40" size="0.015"/>
      <geom name="mast_boom" type="capsule" fromto="-0.29 -0.20 1.40 0.06 -0.20 1.375"
            size="0.015"/>
      <geom name="camera_housing" type="box" pos="0.10 -0.20 1.35" euler="0 35 0"
            size="0.015 0.045 0.013" rgba="0.15 0.15 0.15 1"/>

      <!-- Frame K: x the optical axis, 35° down (robot/edan.yaml: rpy [0, 35deg, 0]). -->
      <site name="camera" pos="0.10 -0.20 1.35" euler="0 35 0"/>
      <!-- The same view as a MuJoCo camera: it looks along -z, so -z = K's x, y = K's z. -->
      <camera name="camera" pos="0.10 -0.20 1.35" xyaxes="0 -1 0 0.573576 0 0.819152"
              fovy="58"/>
      <site name="mouth" pos="0.14 0 1.12"/>
      <site name="mouth_facing" pos="0.14 0 1.12" euler="0 0 180"/>

      <!-- ====================== The arm: 7 DoF, iiwa 7 R800 layout ====================== -->
      <!-- Link lengths: base to shoulder (a2) 0.34 m, shoulder to elbow (a4) 0.40 m, elbow to
           wrist (a6) 0.40 m, wrist to flange 0.126 m. Axes z y z y z y z; at zero all links
           point straight up. Joint limits and torque limits are the LWR III / iiwa 7 ones:
           ±170° (a1, a3, a5, a7), ±120° (a2, a4, a6); 176, 176, 110, 110, 110, 40, 40 N m. -->
      <body name="arm_base" pos="0.20 -0.32 0.70">
        <inertial pos="-0.01 0 0.07" mass="3.5" diaginertia="0.0109 0.0109 0.0086"/>
        <geom class="arm_link" type="cylinder" pos="0 0 0.075" size="0.07 0.075"/>
        <body name="link1" pos="0 0 0.15">
          <joint name="a1" class="arm_joint" axis="0 0 1" range="-170 170"/>
          <inertial pos="0 -0.02 0.11" mass="3.4" diaginertia="0.0227 0.0227 0.0072"/>
          <geom class="arm_link" fromto="0 0 0.02 0 0 0.17" size="0.065"/>
          <body name="link2" pos="0 0 0.19">
            <joint name="a2" class="arm_joint" axis="0 1 0" range="-120 120"/>
            <inertial pos="0 0.02 0.08" mass="3.9" diaginertia="0.0296 0.0296 0.0082"/>
            <geom class="arm_link" fromto="0 0 0 0 0 0.19" size="0.065"/>
            <body name="link3" pos="0 0 0.21">
              <joint name="a3" class="arm_joint" axis="0 0 1" range="-170 170"/>
              <inertial pos="0 0.02 0.12" mass="3.2" diaginertia="0.0209 0.0209 0.0058"/>
              <geom class="arm_link" fromto="0 0 0.02 0 0 0.17" size="0.06"/>
              <body name="link4" pos="0 0 0.19">
                <joint name="a4" class="arm_joint" axis="0 1 0" range="-120 120"/>
                <inertial pos="0 -0.02 0.07" mass="2.6" diaginertia="0.0181 0.0181 0.0047"/>
                <geom class="arm_link" fromto="0 0 0 0 0 0.19" size="0.06"/>
                <!-- The elbow: on the a4 axis, where a3's and a5's axes meet it. -->
                <site name="elbow"/>
                <body name="link5" pos="0 0 0.21">
                  <joint name="a5" class="wrist_joint" axis="0 0 1" range="-170 170"/>
                  <inertial pos="0 0.02 0.11" mass="2.1" diaginertia="0.0125 0.0125 0.0032"/>
                  <geom class="arm_link" fromto="0 0 0.02 0 0 0.17" size="0.055"/>
                  <!-- The forearm's middle: a point the workspace boundaries keep out. -->
                  <site name="forearm" pos="0 0 0.10"/>
                  <body name="link6" pos="0 0 0.19">
                    <joint name="a6" class="wrist_joint" axis="0 1 0" range="-120 120"/>
                    <inertial pos="0 0 0.02" mass="1.6" diaginertia="0.0035 0.0035 0.0024"/>
                    <geom class="arm_link" fromto="0 0 0 0 0 0.06" size="0.055"/>
                    <!-- The wrist, on the a6 axis. -->
                    <site name="wrist"/>
                    <body name="link7" pos="0 0 0.081">
                      <joint name="a7" class="wrist_joint" axis="0 0 1" range="-170 170"/>
                      <inertial pos="0 0 0.02" mass="0.6" diaginertia="0.00043 0.00043 0.00061"/>
                      <geom class="arm_link" type="cylinder" pos="0 0 0.0225" size="0.045 0.0225"
                            rgba="0.3 0.3 0.32 1"/>

                      <!-- ============ The hand: three fingers, one synergy ============ -->
                      <!-- At the flange (0.126 m past a6). Its frame is the EE orientation:
                           x = flange z (approach), z = flange x (up in a side grasp), y = -flange y;
                           a half turn about (1, 0, 1)/√2. -->
                      <body name="hand" pos="0 0 0.045" quat="0 0.70710678 0 0.70710678">
                        <inertial pos="0.05 0 0" mass="0.9" diaginertia="0.00136 0.00136 0.00122"/>
                        <geom name="palm" type="box" pos="0.045 0 0" size="0.045 0.045 0.035"
                              rgba="0.3 0.3 0.32 1"/>
                        <!-- E: the centre of the palm's inner face. -->
                        <site name="ee" pos="0.09 0 0"/>
                        <!-- Time-of-flight sensor between the fingers, looking along EE x. -->
                        <site name="tof" pos="0.09 0 0" zaxis="1 0 0" size="0.005"/>
                        <!-- Open at 0: each finger splayed 20° outwards; closing turns it
                             inwards by up to 70°. The thumb is on +y, the two fingers on -y
                             (one above the other): they close in the palm's x-y plane, so in
                             a side grasp (EE z up) they wrap around an upright object. -->
                        <body name="thumb_link" pos="0.09 0.04 0" euler="0 0 20">
                          <joint name="thumb" class="finger" axis="0 0 -1"/>
                          <inertial pos="0.045 0 0" mass="0.08" diaginertia="4.84e-6 5.64e-5 5.64e-5"/>
                          <geom class="finger" fromto="0 0 0 0.09 0 0"/>
                        </body>
                        <body name="finger_1_link" pos="0.09 -0.04 0.025" euler="0 0 -20">
                          <joint name="finger_1" class="finger" axis="0 0 1"/>
                          <inertial pos="0.045 0 0" mass="0.08" diaginertia="4.84e-6 5.64e-5 5.64e-5"/>
                          <geom class="finger" fromto="0 0 0 0.09 0 0"/>
                        </body>
                        <body name="finger_2_link" pos="0.09 -0.04 -0.025" euler="0 0 -20">
                          <joint name="finger_2" class="finger" axis="0 0 1"/>
                          <inertial pos="0.045 0 0" mass="0.08" diaginertia="4.84e-6 5.64e-5 5.64e-5"/>
                          <geom class="finger" fromto="0 0 0 0.09 0 0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ==================== Wheels: two driven, two casters ==================== -->
      <!-- Anti-tippers, as on rear-wheel-drive power chairs: two rollers 0.30 m behind the
           axle, 3 cm above the floor, frictionless (they roll), so the chair can rear up by
           6 degrees and no more. Without them, the arm caught on an open fridge door while the
           chair turned, and the wheels at their torque limit reared the chair up and over
           onto its back (measured). -->
      <geom name="anti_tip_left" type="sphere" pos="-0.50 0.20 0.06" size="0.03" condim="1"
            rgba="0.08 0.08 0.08 1"/>
      <geom name="anti_tip_right" type="sphere" pos="-0.50 -0.20 0.06" size="0.03" condim="1"
            rgba="0.08 0.08 0.08 1"/>
      <!-- Driven rear wheels: radius 0.17 m, on the axle x = -0.20 m, track 0.58 m. Positive
           rotation about +y rolls the chair forward. -->
      <body name="wheel_left" pos="-0.20 0.29 0.17">
        <joint name="wheel_l" type="hinge" axis="0 1 0" damping="0.05" armature="0.02"/>
        <inertial pos="0 0 0" mass="3.5" diaginertia="0.0263 0.0506 0.0263"/>
        <geom class="tyre" zaxis="0 1 0" size="0.17 0.03"/>
      </body>
      <body name="wheel_right" pos="-0.20 -0.29 0.17">
        <joint name="wheel_r" type="hinge" axis="0 1 0" damping="0.05" armature="0.02"/>
        <inertial pos="0 0 0" mass="3.5" diaginertia="0.0263 0.0506 0.0263"/>
        <geom class="tyre" zaxis="0 1 0" size="0.17 0.03"/>
      </body>
      <!-- Front casters: a fork swivelling about a vertical axis at x = 0.32 m, its wheel
           (radius 0.10 m) trailing 4 cm behind the axis so that it turns into the motion. -->
      <body name="caster_left" pos="0.32 0.25 0.19">
        <joint name="caster_l_swivel" type="hinge" axis="0 0 1" damping="0.02"/>
        <inertial pos="-0.02 0 -0.04" mass="0.6" diaginertia="0.00104 0.00104 0.00064"/>
        <geom type="box" pos="-0.02 0 -0.03" size="0.035 0.035 0.03"/>
        <body name="caster_left_wheel" pos="-0.04 0 -0.09">
          <joint name="caster_l_spin" type="hinge" axis="0 1 0" damping="0.01"/>
          <inertial pos="0 0 0" mass="0.8" diaginertia="0.00217 0.004 0.00217"/>
          <geom class="tyre" zaxis="0 1 0" size="0.10 0.025"/>
        </body>
      </body>
      <body name="caster_right" pos="0.32 -0.25 0.19">
        <joint name="caster_r_swivel" type="hinge" axis="0 0 1" damping="0.02"/>
        <inertial pos="-0.02 0 -0.04" mass="0.6" diaginertia="0.00104 0.00104 0.00064"/>
        <geom type="box" pos="-0.02 0 -0.03" size="0.035 0.035 0.03"/>
        <body name="caster_right_wheel" pos="-0.04 0 -0.09">
          <joint name="caster_r_spin" type="hinge" axis="0 1 0" damping="0.01"/>
          <inertial pos="0 0 0" mass="0.8" diaginertia="0.00217 0.004 0.00217"/>
          <geom class="tyre" zaxis="0 1 0" size="0.10 0.025"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- The grasp synergy: the mean of the three finger angles (rad), and the fingers held
       equal to the thumb, so the hand has one effective DoF. -->
  <tendon>
    <fixed name="grasp">
      <joint joint="thumb" coef="0.33333333"/>
      <joint joint="finger_1" coef="0.33333333"/>
      <joint joint="finger_2" coef="0.33333333"/>
    </fixed>
  </tendon>
  <equality>
    <joint name="finger_1_follows_thumb" joint1="finger_1" joint2="thumb"/>
    <joint name="finger_2_follows_thumb" joint1="finger_2" joint2="thumb"/>
    <!-- The hand held still at a closure (thumb = polycoef[0], set when it is activated):
         while a free object is welded in the hand, its contacts with the robot are off (see
         sctkit/sim/session.py) and this holds the fingers round it instead. -->
    <joint name="hand_lock" joint1="thumb" active="false"/>
  </equality>

  <!-- Torque actuators, ctrl in N m (gear 1), limited to the joints' torque limits. -->
  <actuator>
    <motor name="a1" joint="a1" ctrlrange="-176 176"/>
    <motor name="a2" joint="a2" ctrlrange="-176 176"/>
    <motor name="a3" joint="a3" ctrlrange="-110 110"/>
    <motor name="a4" joint="a4" ctrlrange="-110 110"/>
    <motor name="a5" joint="a5" ctrlrange="-110 110"/>
    <motor name="a6" joint="a6" ctrlrange="-40 40"/>
    <motor name="a7" joint="a7" ctrlrange="-40 40"/>
    <!-- The synergy: a generalized force on the grasp tendon (each finger gets a third of it;
         3 N m gives about 11 N at each fingertip, the largest 6 N m 22 N). -->
    <motor name="hand" tendon="grasp" ctrlrange="-6 6"/>
    <!-- Wheel motors (wheel torque): the PI loop on the wheel velocities (§2.3.2) drives them. -->
    <motor name="wheel_l" joint="wheel_l" ctrlrange="-60 60"/>
    <motor name="wheel_r" joint="wheel_r" ctrlrange="-60 60"/>
  </actuator>

  <sensor>
    <rangefinder name="tof" site="tof" cutoff="2.0"/>
    <tendonpos name="grasp" tendon="grasp"/>
    <jointvel name="wheel_l_vel" joint="wheel_l"/>
    <jointvel name="wheel_r_vel" joint="wheel_r"/>
  </sensor>

  <keyframe>
    <!-- home: the chair at the world origin; the arm ready in front of the chair, the palm at
         about (0.95, -0.32, 0.95) m in C facing forward, EE z up, the elbow out to the right
         (a1..a7 = -43, 79, -114, -95, -11, 52, -58 degrees; keyframe qpos is in radians);
         hand open. qpos order: free joint (x y z, quaternion w x y z), a1..a7, thumb,
         finger_1, finger_2, wheel_l, wheel_r, caster_l_swivel, caster_l_spin,
         caster_r_swivel, caster_r_spin. -->
    <key name="home" qpos="0 0 0 1 0 0 0
                           -0.750492 1.378810 -1.989675 -1.658063 -0.191986 0.907571 -1.012291
                           0 0 0
                           0 0
                           0 0 0 0"/>
  </keyframe>
</mujoco>
