<mujoco model="kondo_khr1">
  <!-- Kondo KHR-1 humanoid as modified by Niehaus, Roefer and Laue (2007), sec. III: 17 DoF (5 per leg:
       hip roll, hip pitch, knee, ankle pitch, ankle roll - no hip yaw; 3 per arm; 1 head, held at 0),
       about 1.5 kg, 38 cm tall, leg length 21 cm (hip point to sole), feet 90 x 65 mm, KRS-784ICS servos,
       joint targets every 12 ms, accelerometers and a gyro on the controller board. -->
  <!-- Leg chain (mjxgait.kinematics.humanoid_leg_fk): hip roll (x) and hip pitch (y) axes meet at the hip
       point, thigh l1 = 90 mm, shank l2 = 90 mm, ankle pitch and roll axes meet at the ankle point,
       sole 30 mm below the ankle. Signs: hip_roll + moves the foot to +y (left), hip_pitch + swings the
       leg forward, knee + bends the knee (shank backward), ankle_pitch + lifts the toes relative to the
       shank, ankle_roll + rolls the sole towards +y (as hip roll). See models/README.md. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.004" integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal">
    <flag eulerdamp="disable"/>
  </option>
  <size memory="1M"/>
  <custom>
    <!-- control period of the servo targets, s (niehaus2007 sec. IV: 12 ms); timestep 0.004 s -> 3 substeps -->
    <numeric name="control_period" data="0.012"/>
  </custom>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.20 0.45 0.22" rgb2="0.17 0.40 0.19" width="256" height="256"/>
    <material name="carpet" texture="grid" texrepeat="8 8" reflectance="0"/>
    <material name="shell" rgba="0.75 0.75 0.78 1"/>
    <material name="limb" rgba="0.2 0.2 0.22 1"/>
    <material name="sole" rgba="0.1 0.1 0.1 1"/>
  </asset>
  <default>
    <!-- servo = DC-motor torque-speed line (models/README.md "Servo model"): torque = clip(kp (target - q), +-tau_stall)
         - (tau_stall / w_noload) qdot. KRS-784ICS: tau_stall = 9.0 kgf cm = 0.88 N m, w_noload = 60 deg / 0.14 s =
         7.48 rad/s -> damping 0.118 N m s/rad; kp 10 N m/rad (stall at 5 deg of error, estimate); armature 0.0006
         (estimate, as the Aibo models) -->
    <joint armature="0.0006" damping="0.118" frictionloss="0"/>
    <position kp="10" forcerange="-0.88 0.88" inheritrange="1"/>
    <geom contype="0" conaffinity="0" condim="3"/>
    <default class="limb">
      <geom type="capsule" material="limb"/>
    </default>
    <default class="sole">
      <!-- 90 x 65 mm foot plate (sec. III), 10 mm thick, centred 5 mm outward of the ankle (the hips are 60 mm apart:
           a centred 65 mm plate would overlap its neighbour standing); the soles and the torso collide with the floor,
           and the legs with each other through the <pair>s below -->
      <geom type="box" size="0.045 0.0325 0.005" contype="1" conaffinity="0" condim="3" friction="1.0 0.005 0.0001" material="sole"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0.3 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <!-- RoboCup kid-size carpet (sec. VI-B): sliding friction 1.0; priority 2: the floor sets every contact's friction
         and softness (mjxgait.terrain surfaces change them) -->
    <geom name="floor" type="plane" priority="2" size="0 0 0.05" material="carpet" contype="0" conaffinity="1" condim="3" friction="1.0 0.005 0.0001"/>
    <!-- torso origin = the hip point (centre between the two hip joints); standing: sole 180 mm below it -->
    <body name="torso" pos="0 0 0.18">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0.45 -0.75 0.3" xyaxes="0.86 0.51 0 -0.15 0.26 0.95"/>
      <site name="imu" pos="0 0 0.07" size="0.005"/>
      <!-- trunk with controller board, PDA, battery and the shoulder servos (fall detection: it collides with the floor) -->
      <geom name="torso" type="box" size="0.035 0.055 0.06" pos="0 0 0.08" mass="0.62" contype="1" conaffinity="0" material="shell"/>
      <geom name="pelvis" type="box" size="0.02 0.05 0.012" pos="0 0 0.012" mass="0.04" material="limb"/>
      <body name="head" pos="0 0 0.14">
        <joint name="head" axis="0 0 1" range="-1.57 1.57"/>
        <geom name="head" type="box" size="0.02 0.025 0.03" pos="0 0 0.03" mass="0.04" material="shell"/>
      </body>
      <!-- left leg: hip joint 30 mm left of the hip point -->
      <body name="l_thigh" pos="0 0.03 0">
        <joint name="l_hip_roll" axis="1 0 0" range="-0.7 0.7"/>
        <joint name="l_hip_pitch" axis="0 -1 0" range="-1.6 1.6"/>
        <geom name="l_thigh" class="limb" fromto="0 0 0 0 0 -0.09" size="0.014" mass="0.12"/>
        <body name="l_shank" pos="0 0 -0.09">
          <joint name="l_knee" axis="0 1 0" range="0 2.4"/>
          <geom name="l_shank" class="limb" fromto="0 0 0 0 0 -0.09" size="0.012" mass="0.05"/>
          <body name="l_foot" pos="0 0 -0.09">
            <joint name="l_ankle_pitch" axis="0 -1 0" range="-1.5 1.5"/>
            <joint name="l_ankle_roll" axis="1 0 0" range="-0.7 0.7"/>
            <geom name="l_ankle" class="limb" fromto="0 0 0 0 0 -0.02" size="0.012" mass="0.04"/>
            <geom name="l_foot" class="sole" pos="0 0.005 -0.025" mass="0.04"/>
            <site name="l_sole" pos="0 0 -0.03" size="0.004" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>
      <!-- right leg -->
      <body name="r_thigh" pos="0 -0.03 0">
        <joint name="r_hip_roll" axis="1 0 0" range="-0.7 0.7"/>
        <joint name="r_hip_pitch" axis="0 -1 0" range="-1.6 1.6"/>
        <geom name="r_thigh" class="limb" fromto="0 0 0 0 0 -0.09" size="0.014" mass="0.12"/>
        <body name="r_shank" pos="0 0 -0.09">
          <joint name="r_knee" axis="0 1 0" range="0 2.4"/>
          <geom name="r_shank" class="limb" fromto="0 0 0 0 0 -0.09" size="0.012" mass="0.05"/>
          <body name="r_foot" pos="0 0 -0.09">
            <joint name="r_ankle_pitch" axis="0 -1 0" range="-1.5 1.5"/>
            <joint name="r_ankle_roll" axis="1 0 0" range="-0.7 0.7"/>
            <geom name="r_ankle" class="limb" fromto="0 0 0 0 0 -0.02" size="0.012" mass="0.04"/>
            <geom name="r_foot" class="sole" pos="0 -0.005 -0.025" mass="0.04"/>
            <site name="r_sole" pos="0 0 -0.03" size="0.004" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>
      <!-- arms: shoulder pitch (+ forward), shoulder roll (+ outward), elbow (+ forearm forward); 0 = hanging down -->
      <body name="l_upper_arm" pos="0 0.07 0.125">
        <joint name="l_shoulder_pitch" axis="0 -1 0" range="-3.1 3.1"/>
        <joint name="l_shoulder_roll" axis="1 0 0" range="-0.2 3.1"/>
        <geom name="l_upper_arm" class="limb" fromto="0 0.012 0 0 0.012 -0.07" size="0.012" mass="0.09"/>
        <body name="l_forearm" pos="0 0.012 -0.07">
          <joint name="l_elbow" axis="0 -1 0" range="-0.2 2.4"/>
          <geom name="l_forearm" class="limb" fromto="0 0 0 0 0 -0.07" size="0.011" mass="0.06"/>
        </body>
      </body>
      <body name="r_upper_arm" pos="0 -0.07 0.125">
        <joint name="r_shoulder_pitch" axis="0 -1 0" range="-3.1 3.1"/>
        <joint name="r_shoulder_roll" axis="-1 0 0" range="-0.2 3.1"/>
        <geom name="r_upper_arm" class="limb" fromto="0 -0.012 0 0 -0.012 -0.07" size="0.012" mass="0.09"/>
        <body name="r_forearm" pos="0 -0.012 -0.07">
          <joint name="r_elbow" axis="0 -1 0" range="-0.2 2.4"/>
          <geom name="r_forearm" class="limb" fromto="0 0 0 0 0 -0.07" size="0.011" mass="0.06"/>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <!-- the legs collide with each other (sole-sole, sole-shin, shin-shin): a crossing step is stopped, not walked
         through. Pair contacts take their own friction (sole on sole 0.5, an estimate) -->
    <pair name="sole_sole" geom1="l_foot" geom2="r_foot" condim="3" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair name="l_sole_r_shin" geom1="l_foot" geom2="r_shank" condim="3" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair name="r_sole_l_shin" geom1="r_foot" geom2="l_shank" condim="3" friction="0.5 0.5 0.005 0.0001 0.0001"/>
    <pair name="shin_shin" geom1="l_shank" geom2="r_shank" condim="3" friction="0.5 0.5 0.005 0.0001 0.0001"/>
  </contact>
  <actuator>
    <!-- KRS-784ICS position servos (defaults above); ctrlrange = joint range. Order: left leg, right leg (hip roll,
         hip pitch, knee, ankle pitch, ankle roll), left arm, right arm (shoulder pitch, shoulder roll, elbow), head -->
    <position name="l_hip_roll" joint="l_hip_roll"/>
    <position name="l_hip_pitch" joint="l_hip_pitch"/>
    <position name="l_knee" joint="l_knee"/>
    <position name="l_ankle_pitch" joint="l_ankle_pitch"/>
    <position name="l_ankle_roll" joint="l_ankle_roll"/>
    <position name="r_hip_roll" joint="r_hip_roll"/>
    <position name="r_hip_pitch" joint="r_hip_pitch"/>
    <position name="r_knee" joint="r_knee"/>
    <position name="r_ankle_pitch" joint="r_ankle_pitch"/>
    <position name="r_ankle_roll" joint="r_ankle_roll"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll"/>
    <position name="l_elbow" joint="l_elbow"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll"/>
    <position name="r_elbow" joint="r_elbow"/>
    <position name="head" joint="head"/>
  </actuator>
  <keyframe>
    <!-- standing (mjxgait.kinematics.humanoid_leg_ik): each sole 180 mm straight below its hip joint, flat, 0.5 mm into the floor (every
         sole corner in contact on both backends); arms
         0.571 rad out (shoulder roll = pi/2 + armRollOrigin, niehaus2007 Table I), head 0 -->
    <key name="home" qpos="0 0 0.1795 1 0 0 0 0 0 0.585686 1.17137 0.585685 -0 0 0.585686 1.17137 0.585685 -0 0 0.570796 0 0 0.570796 0" ctrl="0 0.585686 1.17137 0.585685 -0 0 0.585686 1.17137 0.585685 -0 0 0.570796 0 0 0.570796 0 0"/>
  </keyframe>
  <sensor>
    <accelerometer name="accelerometer" site="imu"/>
    <gyro name="gyro" site="imu"/>
    <framepos name="l_sole_pos" objtype="site" objname="l_sole"/>
    <framepos name="r_sole_pos" objtype="site" objname="r_sole"/>
    <contact name="l_foot_contact" geom1="l_foot" num="1" data="found"/>
    <contact name="r_foot_contact" geom1="r_foot" num="1" data="found"/>
  </sensor>
</mujoco>
