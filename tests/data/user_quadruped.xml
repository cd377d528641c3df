<!-- A small quadruped written for mjxgait's tests of robots.from_mjcf: no paper uses it, and it
     breaks every convention of the shipped models on purpose, as a model from a public collection
     would: the trunk is "base_link" (no body named "torso"), the floor is "ground", there is no
     "home" keyframe and no control_period, the foot spheres have no names, the legs are ordered
     abduction / hip pitch / knee (not the Aibo's rotator / abductor / knee) with rotated body frames
     (zero joint angles give a bent knee), and the contact cone is elliptic (converted for MJX). -->
<mujoco model="user_quadruped">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" cone="elliptic" impratio="10" iterations="6" ls_iterations="8"/>

  <default>
    <joint damping="0.3" armature="0.005"/>
    <geom friction="1.0 0.005 0.0001" rgba="0.6 0.6 0.7 1"/>
    <position kp="30" forcerange="-12 12"/>
    <default class="abduction">
      <joint axis="1 0 0" range="-0.6 0.6"/>
      <position ctrlrange="-0.6 0.6"/>
    </default>
    <default class="hip">
      <joint axis="0 1 0" range="-1.2 1.2"/>
      <position ctrlrange="-1.2 1.2"/>
    </default>
    <default class="knee">
      <joint axis="0 1 0" range="-0.9 0.9"/>
      <position ctrlrange="-0.9 0.9"/>
    </default>
    <default class="thigh">
      <geom type="capsule" size="0.018" fromto="0 0 0 0 0 -0.14" contype="0" conaffinity="0" mass="0.35"/>
    </default>
    <default class="calf">
      <geom type="capsule" size="0.012" fromto="0 0 0 0 0 -0.14" contype="0" conaffinity="0" mass="0.12"/>
    </default>
    <default class="toe">
      <geom type="sphere" size="0.02" pos="0 0 -0.14" mass="0.03" rgba="0.2 0.2 0.2 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="ground" type="plane" size="10 10 0.1" rgba="0.8 0.85 0.8 1"/>
    <body name="base_link" pos="0 0 0.32">
      <freejoint name="floating_base"/>
      <geom type="box" size="0.17 0.07 0.04" mass="3.5"/>
      <geom type="sphere" size="0.04" pos="0.2 0 0.03" mass="0.2"/>
      <!-- front right: abduction body at the trunk corner; thigh pitched forward, calf back -->
      <body name="FR_hip" pos="0.15 -0.08 0">
        <joint name="FR_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.025 0.02" quat="0.7071 0.7071 0 0" contype="0" conaffinity="0" mass="0.2"/>
        <body name="FR_thigh" pos="0 -0.03 0" euler="0 0.6 0">
          <joint name="FR_thigh_joint" class="hip"/>
          <geom class="thigh"/>
          <body name="FR_calf" pos="0 0 -0.14" euler="0 -1.2 0">
            <joint name="FR_calf_joint" class="knee"/>
            <geom class="calf"/>
            <geom class="toe"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.15 0.08 0">
        <joint name="FL_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.025 0.02" quat="0.7071 0.7071 0 0" contype="0" conaffinity="0" mass="0.2"/>
        <body name="FL_thigh" pos="0 0.03 0" euler="0 0.6 0">
          <joint name="FL_thigh_joint" class="hip"/>
          <geom class="thigh"/>
          <body name="FL_calf" pos="0 0 -0.14" euler="0 -1.2 0">
            <joint name="FL_calf_joint" class="knee"/>
            <geom class="calf"/>
            <geom class="toe"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.15 -0.08 0">
        <joint name="RR_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.025 0.02" quat="0.7071 0.7071 0 0" contype="0" conaffinity="0" mass="0.2"/>
        <body name="RR_thigh" pos="0 -0.03 0" euler="0 0.6 0">
          <joint name="RR_thigh_joint" class="hip"/>
          <geom class="thigh"/>
          <body name="RR_calf" pos="0 0 -0.14" euler="0 -1.2 0">
            <joint name="RR_calf_joint" class="knee"/>
            <geom class="calf"/>
            <geom class="toe"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.15 0.08 0">
        <joint name="RL_hip_joint" class="abduction"/>
        <geom type="cylinder" size="0.025 0.02" quat="0.7071 0.7071 0 0" contype="0" conaffinity="0" mass="0.2"/>
        <body name="RL_thigh" pos="0 0.03 0" euler="0 0.6 0">
          <joint name="RL_thigh_joint" class="hip"/>
          <geom class="thigh"/>
          <body name="RL_calf" pos="0 0 -0.14" euler="0 -1.2 0">
            <joint name="RL_calf_joint" class="knee"/>
            <geom class="calf"/>
            <geom class="toe"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FR_hip" joint="FR_hip_joint" class="abduction"/>
    <position name="FR_thigh" joint="FR_thigh_joint" class="hip"/>
    <position name="FR_calf" joint="FR_calf_joint" class="knee"/>
    <position name="FL_hip" joint="FL_hip_joint" class="abduction"/>
    <position name="FL_thigh" joint="FL_thigh_joint" class="hip"/>
    <position name="FL_calf" joint="FL_calf_joint" class="knee"/>
    <position name="RR_hip" joint="RR_hip_joint" class="abduction"/>
    <position name="RR_thigh" joint="RR_thigh_joint" class="hip"/>
    <position name="RR_calf" joint="RR_calf_joint" class="knee"/>
    <position name="RL_hip" joint="RL_hip_joint" class="abduction"/>
    <position name="RL_thigh" joint="RL_thigh_joint" class="hip"/>
    <position name="RL_calf" joint="RL_calf_joint" class="knee"/>
  </actuator>
</mujoco>
