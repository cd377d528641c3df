<mujoco model="simtwo_humanoid10_mipsd">
  <!-- MIPSD-like variant of simtwo_humanoid10 (models/README.md; a P servo + series spring: no backlash, no omega_ref loop): every servo is a motor rotor (the actuated joint, named as in -->
  <!-- simtwo_humanoid10, with the reflected motor inertia as armature and the back-EMF damping) coupled to the link by -->
  <!-- a spring-damper gearbox joint {joint}_gearbox (stiffness 40 N m/rad identified, damping 0.05 N m s/rad estimated), after -->
  <!-- Lima et al.'s motor-inertia-plus-spring-damper model. Everything else is simtwo_humanoid10. -->
  <!-- A small humanoid in the class of the SimTwo humanoid of Lima et al. (a Robotis Bioloid-sized robot): -->
  <!-- 10 leg joints driven by Dynamixel AX-12-class position servos, arms and head fixed to the torso. -->
  <!-- Joints per leg, outer to inner: hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll; see models/README.md. -->
  <!-- Geometry, torso mass and gearbox stiffness identified (scripts/identify_lima.py, models/README.md). -->
  <!-- Sign convention (mjxgait/papers/lima/gait.py maps the paper's x0 columns onto it): every pitch joint turns about -y, -->
  <!-- so a positive hip pitch swings the thigh forward, a negative knee bends the knee (shank backwards), and the -->
  <!-- foot's pitch relative to the torso is hip + knee + ankle; every roll joint turns about +x (a positive hip roll -->
  <!-- moves the foot to the robot's left). -->
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" solver="Newton" iterations="8" ls_iterations="16" cone="pyramidal">
    <flag eulerdamp="disable"/>
  </option>
  <size memory="1M"/>
  <custom>
    <!-- servo targets updated every 8 ms; physics timestep 0.002 s -> 4 substeps. implicitfast treats only damping implicitly: the stiff gearbox -->
    <!-- springs are integrated explicitly and are not converged at 2 ms (f(x0) 0.115 m, 0.082 m at 1 ms); mjxgait.papers.lima.world "converged" runs 1 ms -->
    <numeric name="control_period" data="0.008"/>
  </custom>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.42 0.44" rgb2="0.36 0.36 0.38" width="256" height="256"/>
    <material name="ground" texture="grid" texrepeat="8 8" reflectance="0"/>
    <material name="shell" rgba="0.2 0.3 0.7 1"/>
    <material name="limb" rgba="0.25 0.25 0.27 1"/>
    <material name="sole" rgba="0.1 0.1 0.1 1"/>
  </asset>
  <default>
    <!-- AX-12 servo as a DC-motor torque-speed line (models/README.md "simtwo_humanoid10"):
         torque = clip(kp (target - q), +-1.5 N m) - (1.5 / 6.18) qdot; armature = 254^2 x rotor inertia -->
    <joint armature="0.00065" damping="0.243" frictionloss="0"/>
    <position kp="9.2" forcerange="-1.5 1.5" inheritrange="1"/>
    <default class="pitch">
      <joint axis="0 -1 0"/>
      <default class="pitch_gearbox">
        <joint armature="0" damping="0.05" stiffness="40" range="-30 30"/>
      </default>
    </default>
    <default class="roll">
      <joint axis="1 0 0"/>
      <default class="roll_gearbox">
        <joint armature="0" damping="0.05" stiffness="40" range="-30 30"/>
      </default>
    </default>
    <geom contype="0" conaffinity="0" condim="3"/>
    <default class="limb">
      <geom type="capsule" material="limb"/>
    </default>
    <default class="foot">
      <geom type="box" size="0.0559 0.0377 0.005" contype="1" conaffinity="0" condim="3" friction="1.0 0.005 0.0001" material="sole"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0.3 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" priority="2" size="0 0 0.05" material="ground" contype="0" conaffinity="1" condim="3" friction="1.0 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.25">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0.35 -0.7 0.1" xyaxes="0.9 0.44 0 -0.1 0.2 0.97"/>
      <!-- torso box (controller, battery, 6 arm servos' frame) collides with the floor: a fallen robot lies on it -->
      <geom name="torso" type="box" size="0.035 0.065 0.06" pos="-0.0062 0 0" mass="0.35" contype="1" conaffinity="0" material="shell"/>
      <geom name="head" type="sphere" size="0.03" pos="0 0 0.095" mass="0.08" material="shell"/>
      <!-- arms fixed along the torso (3 AX-12 each, 55 g, plus brackets) -->
      <geom name="left_arm" class="limb" fromto="0 0.085 0.05 0 0.085 -0.06" size="0.016" mass="0.2"/>
      <geom name="right_arm" class="limb" fromto="0 -0.085 0.05 0 -0.085 -0.06" size="0.016" mass="0.2"/>
      <!-- left leg: hip roll, hip pitch | knee | ankle pitch, ankle roll (outer to inner) -->
      <body name="left_thigh" pos="0 0.0430 -0.075">
        <joint name="left_hip_roll" class="roll" range="-45 45"/>
        <joint name="left_hip_roll_gearbox" class="roll_gearbox"/>
        <joint name="left_hip_pitch" class="pitch" range="-90 100"/>
        <joint name="left_hip_pitch_gearbox" class="pitch_gearbox"/>
        <geom name="left_thigh" class="limb" fromto="0 0 0 0 0 -0.0600" size="0.016" mass="0.13"/>
        <body name="left_shank" pos="0 0 -0.0600">
          <joint name="left_knee" class="pitch" range="-130 5"/>
          <joint name="left_knee_gearbox" class="pitch_gearbox"/>
          <geom name="left_shank" class="limb" fromto="0 0 0 0 0 -0.0730" size="0.016" mass="0.11"/>
          <body name="left_ankle" pos="0 0 -0.0730">
            <joint name="left_ankle_pitch" class="pitch" range="-80 80"/>
            <joint name="left_ankle_pitch_gearbox" class="pitch_gearbox"/>
            <joint name="left_ankle_roll" class="roll" range="-45 45"/>
            <joint name="left_ankle_roll_gearbox" class="roll_gearbox"/>
            <geom name="left_foot" class="foot" pos="-0.0023 0.003 -0.0234" mass="0.07"/>
            <site name="left_sole" pos="-0.0023 0.003 -0.0284" size="0.004" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>
      <!-- right leg: hip roll, hip pitch | knee | ankle pitch, ankle roll (outer to inner) -->
      <body name="right_thigh" pos="0 -0.0430 -0.075">
        <joint name="right_hip_roll" class="roll" range="-45 45"/>
        <joint name="right_hip_roll_gearbox" class="roll_gearbox"/>
        <joint name="right_hip_pitch" class="pitch" range="-90 100"/>
        <joint name="right_hip_pitch_gearbox" class="pitch_gearbox"/>
        <geom name="right_thigh" class="limb" fromto="0 0 0 0 0 -0.0600" size="0.016" mass="0.13"/>
        <body name="right_shank" pos="0 0 -0.0600">
          <joint name="right_knee" class="pitch" range="-130 5"/>
          <joint name="right_knee_gearbox" class="pitch_gearbox"/>
          <geom name="right_shank" class="limb" fromto="0 0 0 0 0 -0.0730" size="0.016" mass="0.11"/>
          <body name="right_ankle" pos="0 0 -0.0730">
            <joint name="right_ankle_pitch" class="pitch" range="-80 80"/>
            <joint name="right_ankle_pitch_gearbox" class="pitch_gearbox"/>
            <joint name="right_ankle_roll" class="roll" range="-45 45"/>
            <joint name="right_ankle_roll_gearbox" class="roll_gearbox"/>
            <geom name="right_foot" class="foot" pos="-0.0023 -0.003 -0.0234" mass="0.07"/>
            <site name="right_sole" pos="-0.0023 -0.003 -0.0284" size="0.004" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>

    </body>
  </worldbody>
  <contact>
    <!-- the soles and shanks collide with each other (they pass through each other otherwise); solref: a stiff contact, 2 timesteps -->
    <pair name="soles" solref="0.004 1" geom1="left_foot" geom2="right_foot" condim="3" friction="1.0 1.0 0.005 0.0001 0.0001"/>
    <pair name="left_foot_right_shank" geom1="left_foot" geom2="right_shank" condim="3" solref="0.004 1"/>
    <pair name="right_foot_left_shank" geom1="right_foot" geom2="left_shank" condim="3" solref="0.004 1"/>
    <pair name="shanks" geom1="left_shank" geom2="right_shank" condim="3" solref="0.004 1"/>
  </contact>
  <actuator>
    <!-- AX-12 position servos: kp 9.2 N m/rad, torque limit +-1.5 N m, no kv; ctrlrange = joint range -->
    <position name="left_hip_roll" class="roll" joint="left_hip_roll"/>
    <position name="left_hip_pitch" class="pitch" joint="left_hip_pitch"/>
    <position name="left_knee" class="pitch" joint="left_knee"/>
    <position name="left_ankle_pitch" class="pitch" joint="left_ankle_pitch"/>
    <position name="left_ankle_roll" class="roll" joint="left_ankle_roll"/>
    <position name="right_hip_roll" class="roll" joint="right_hip_roll"/>
    <position name="right_hip_pitch" class="pitch" joint="right_hip_pitch"/>
    <position name="right_knee" class="pitch" joint="right_knee"/>
    <position name="right_ankle_pitch" class="pitch" joint="right_ankle_pitch"/>
    <position name="right_ankle_roll" class="roll" joint="right_ankle_roll"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0.233692 1 0 0 0 0 0 0.174533 0 -0.436332 0 0.261799 0 0 0 0 0 0.174533 0 -0.453786 0 0.261799 0 0 0" ctrl="0.000000 0.174533 -0.436332 0.261799 0.000000 0.000000 0.174533 -0.453786 0.261799 0.000000"/>
  </keyframe>
  <sensor>
    <framepos name="left_sole_pos" objtype="site" objname="left_sole"/>
    <framepos name="right_sole_pos" objtype="site" objname="right_sole"/>
    <contact name="left_foot_contact" geom1="left_foot" num="1" data="found"/>
    <contact name="right_foot_contact" geom1="right_foot" num="1" data="found"/>
  </sensor>
</mujoco>
