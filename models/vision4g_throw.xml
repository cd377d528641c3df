<mujoco model="vision4g_throw">
  <!-- Kid-size humanoid of the Vstone VisiON 4G class (kawai: Kawai et al., RoboCup 2012) reduced to the four
       throwing DoFs of its Fig. 3: shoulder pitch, elbow roll (the hands hold the ball and open to release it), waist
       pitch and the knee DoF (hip, knee and ankle pitch of both legs, six motors, commanded together).
       About 40 cm tall standing, 2.5 kg; sizes, masses and servo constants in models/README.md ("vision4g_throw").
       The ball (tennis-ball class, see the README) is held by the weld "grip" to the left forearm; the throw's
       Command.eq_active switches it off once the hands have opened past a threshold (kawai gait.py), then the ball flies
       under physics. -->
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal">
    <flag eulerdamp="disable"/>
  </option>
  <size memory="2M"/>
  <custom>
    <!-- servo-target update period, s; the throw is 10 steps of 1/30 s (kawai sec. 4), sampled every 4 ms -->
    <numeric name="control_period" data="0.004"/>
    <!-- why the leg-crossing collision test has nothing to collide here (tests/test_foot_collisions.py) -->
    <text name="no_leg_crossing" data="the throw's legs only pitch (hip, knee, ankle in the sagittal plane, mirrored): no joint swings one leg into the other"/>
  </custom>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.30 0.50 0.30" rgb2="0.26 0.44 0.26" width="256" height="256"/>
    <material name="turf" texture="grid" texrepeat="10 10" reflectance="0"/>
    <material name="shell" rgba="0.85 0.85 0.87 1"/>
    <material name="limb" rgba="0.25 0.25 0.27 1"/>
    <material name="ball" rgba="1.0 0.45 0.05 1"/>
  </asset>
  <default>
    <!-- servo = DC-motor torque-speed line (models/README.md "Servo model"): clip(kp (target - q), +-tau_stall)
         - (tau_stall / w_noload) qdot; tau_stall 2.5 N m, w_noload 12.0 rad/s (estimates, README): damping 2.5 / 12 -->
    <joint armature="0.002" damping="0.2083" frictionloss="0"/>
    <position kp="60" forcerange="-2.5 2.5" inheritrange="1"/>
    <geom contype="0" conaffinity="0" condim="3"/>
    <default class="limb">
      <geom type="capsule" material="limb"/>
    </default>
    <default class="foot">
      <geom type="box" size="0.05 0.03 0.006" contype="1" conaffinity="0" friction="1.0 0.005 0.0001" material="limb"/>
    </default>
    <default class="hand">
      <!-- hands touch the ball (contype 2 / conaffinity 2), nothing else -->
      <geom type="sphere" size="0.012" contype="2" conaffinity="2" friction="1.0 0.005 0.0001" material="limb"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0.3 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" priority="2" size="0 0 0.05" material="turf" contype="0" conaffinity="1" condim="3"
          friction="1.0 0.005 0.0001"/>
    <!-- torso = pelvis (free joint first); legs below, the waist joint above -->
    <body name="torso" pos="0 0 0.186">
      <freejoint name="root"/>
      <camera name="track" pos="0.45 -1.1 0.35" xyaxes="0.93 0.37 0 -0.1 0.25 0.96" mode="fixed"/>
      <geom name="pelvis" type="box" size="0.03 0.055 0.02" mass="0.45" contype="1" conaffinity="0" material="shell"/>
      <body name="chest" pos="0 0 0.025">
        <joint name="waist" axis="0 1 0" range="-35 45"/>
        <geom name="chest" type="box" size="0.035 0.06 0.055" pos="0 0 0.065" mass="0.8" material="shell"/>
        <geom name="head" type="sphere" size="0.033" pos="0 0 0.165" mass="0.15" material="shell"/>
        <!-- left arm: shoulder pitch about -y (positive raises the arm forward; 180 = straight up), elbow roll about
             +x (positive turns the forearm inward, towards the ball) -->
        <body name="l_upper_arm" pos="0 0.077 0.125">
          <joint name="l_shoulder" axis="0 -1 0" range="-30 240"/>
          <geom name="l_upper_arm" class="limb" fromto="0 0 0 0 0 -0.06" size="0.014" mass="0.08"/>
          <body name="l_forearm" pos="0 0 -0.06">
            <joint name="l_elbow" axis="-1 0 0" range="-40 40"/>
            <geom name="l_forearm" class="limb" fromto="0 0 0 0 0 -0.058" size="0.012" mass="0.06"/>
            <geom name="l_hand" class="hand" pos="0 0 -0.07" mass="0.01"/>
          </body>
        </body>
        <body name="r_upper_arm" pos="0 -0.077 0.125">
          <joint name="r_shoulder" axis="0 -1 0" range="-30 240"/>
          <geom name="r_upper_arm" class="limb" fromto="0 0 0 0 0 -0.06" size="0.014" mass="0.08"/>
          <body name="r_forearm" pos="0 0 -0.06">
            <joint name="r_elbow" axis="1 0 0" range="-40 40"/>
            <geom name="r_forearm" class="limb" fromto="0 0 0 0 0 -0.058" size="0.012" mass="0.06"/>
            <geom name="r_hand" class="hand" pos="0 0 -0.07" mass="0.01"/>
          </body>
        </body>
      </body>
      <!-- legs: hip, knee, ankle pitch about +y; a squat is hip = ankle = -knee / 2 (thigh and shin 9 cm) -->
      <body name="l_thigh" pos="0 0.035 -0.02">
        <joint name="l_hip" axis="0 1 0" range="-60 30"/>
        <geom name="l_thigh" class="limb" fromto="0 0 0 0 0 -0.09" size="0.018" mass="0.15"/>
        <body name="l_shin" pos="0 0 -0.09">
          <joint name="l_knee" axis="0 1 0" range="0 120"/>
          <geom name="l_shin" class="limb" fromto="0 0 0 0 0 -0.09" size="0.016" mass="0.12"/>
          <body name="l_foot_body" pos="0 0 -0.09">
            <joint name="l_ankle" axis="0 1 0" range="-60 30"/>
            <geom name="l_foot" class="foot" pos="-0.02 0 -0.02" mass="0.1"/>
            <site name="l_toe" pos="0.03 0 -0.026" size="0.004" rgba="1 0 0 0.6"/>
          </body>
        </body>
      </body>
      <body name="r_thigh" pos="0 -0.035 -0.02">
        <joint name="r_hip" axis="0 1 0" range="-60 30"/>
        <geom name="r_thigh" class="limb" fromto="0 0 0 0 0 -0.09" size="0.018" mass="0.15"/>
        <body name="r_shin" pos="0 0 -0.09">
          <joint name="r_knee" axis="0 1 0" range="0 120"/>
          <geom name="r_shin" class="limb" fromto="0 0 0 0 0 -0.09" size="0.016" mass="0.12"/>
          <body name="r_foot_body" pos="0 0 -0.09">
            <joint name="r_ankle" axis="0 1 0" range="-60 30"/>
            <geom name="r_foot" class="foot" pos="-0.02 0 -0.02" mass="0.1"/>
            <site name="r_toe" pos="0.03 0 -0.026" size="0.004" rgba="1 0 0 0.6"/>
          </body>
        </body>
      </body>
    </body>
    <!-- the ball: diameter 67 mm, mass 57.7 g (README); collides with the floor (contype 1 conaffinity 1) and the
         hands (2) -->
    <body name="ball" pos="0 0 0.5">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.0335" mass="0.0577" contype="3" conaffinity="3" condim="3"
            friction="0.8 0.005 0.0001" material="ball"/>
      <site name="ball" size="0.005"/>
    </body>
  </worldbody>
  <equality>
    <weld name="grip" body1="ball" body2="l_forearm" solref="0.004 1" relpose="0.040499 0.077000 -0.048265 0.333367 -0.076446 0.915920 0.210032"/>
  </equality>
  <contact>
    <exclude body1="ball" body2="chest"/>
    <!-- the soles collide with each other (issue 23: every humanoid); feet otherwise touch only the floor and the ball -->
    <pair name="soles" geom1="l_foot" geom2="r_foot" condim="3" friction="1.0 1.0 0.005 0.0001 0.0001"/>
  </contact>
  <actuator>
    <position name="l_shoulder" joint="l_shoulder"/>
    <position name="r_shoulder" joint="r_shoulder"/>
    <position name="l_elbow" joint="l_elbow"/>
    <position name="r_elbow" joint="r_elbow"/>
    <position name="waist" joint="waist"/>
    <position name="l_hip" joint="l_hip"/>
    <position name="l_knee" joint="l_knee"/>
    <position name="l_ankle" joint="l_ankle"/>
    <position name="r_hip" joint="r_hip"/>
    <position name="r_knee" joint="r_knee"/>
    <position name="r_ankle" joint="r_ankle"/>
  </actuator>
  <sensor>
    <contact name="l_foot_contact" geom1="l_foot" num="1" data="found"/>
    <contact name="r_foot_contact" geom1="r_foot" num="1" data="found"/>
    <contact name="ball_floor" geom1="ball" geom2="floor" num="1" data="found"/>
    <framepos name="ball_pos" objtype="site" objname="ball"/>
    <framepos name="l_toe_pos" objtype="site" objname="l_toe"/>
  </sensor>
  <keyframe>
    <!-- the start pose of the throw: arms overhead and back (shoulders 200 deg), hands closed on the ball (elbows 25.83 deg inward), waist leaning back 20 deg, knees bent 60 deg (hips and ankles -30 deg) -->
    <key name="home" qpos="0.000000 0.000000 0.201885 1.000000 0.000000 0.000000 0.000000 -0.349066 3.490659 0.450832 3.490659 0.450832 -0.523599 1.047198 -0.523599 -0.523599 1.047198 -0.523599 -0.121819 0.000000 0.438574 1.000000 0.000000 0.000000 0.000000"
         ctrl="3.490659 3.490659 0.450832 0.450832 -0.349066 -0.523599 1.047198 -0.523599 -0.523599 1.047198 -0.523599"/>
  </keyframe>
</mujoco>
