<mujoco model="sony_openr">
  <!-- Sony OPEN-R prototype quadruped (hornby2005). Approximated: mass ~1.4 kg, body ~25 cm long -->
  <!-- (1020 cm/min = 40 body lengths/min), walking body height ~90 mm (hornby2005 Table I 'body center' 85-95 mm). -->
  <!-- l1 = l2 = 74 mm (sized so the paper's Table I trot and pace are reachable: scripts/hornby2005_openr_sizing.py), -->
  <!-- knee range -30 ... 150 deg (the pace's 29.5 mm swing at 80 mm paw depth folds the leg to 142 deg), -->
  <!-- hips at x = +-55 mm, y = +-48 mm. Same joint structure and names as aibo_ers7. -->
  <!-- Leg joints follow the canonical leg frame of mjxgait.kinematics (rong2009 eq. 5); see mjxgait/robots.py. -->
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.004" integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal">
    <flag eulerdamp="disable"/>
  </option>
  <size memory="1M"/>
  <custom>
    <!-- control period of the servo targets, s (rong2009 and hornby2005: 8 ms); physics timestep 0.004 s -> 2 substeps -->
    <numeric name="control_period" data="0.008"/>
  </custom>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.36 0.30" rgb2="0.36 0.31 0.26" width="256" height="256"/>
    <material name="carpet" texture="grid" texrepeat="8 8" reflectance="0"/>
    <material name="shell" rgba="0.55 0.55 0.58 1"/>
    <material name="limb" rgba="0.25 0.25 0.27 1"/>
    <material name="paw" rgba="0.1 0.1 0.1 1"/>
  </asset>
  <default>
    <!-- servo = DC-motor torque-speed line (models/README.md "Servo model"): torque = clip(kp (target - q), +-tau_stall)
         - (tau_stall / w_noload) qdot (no actuator kv: the back-EMF damping already damps the servo, zeta ~ 1.2,
         and MJX differentiates a force-clamped kv where native MuJoCo does not, see models/README.md); the clip is the actuator forcerange, the back-EMF term the joint damping
         (MuJoCo applies it outside the clip); armature = reflected rotor inertia (gear ratio^2 x rotor inertia) -->
    <joint armature="0.0006" frictionloss="0"/>
    <position forcerange="-0.8 0.8" inheritrange="1"/>
    <!-- per joint kind: damping = tau_stall / w_noload (w_noload rotator 2.81, abductor 2.5, knee 2.84 rad/s) -->
    <default class="rotator">
      <joint damping="0.285"/>
      <position kp="8.0"/>
    </default>
    <default class="abductor">
      <joint damping="0.32"/>
      <position kp="5.7"/>
    </default>
    <default class="knee">
      <joint damping="0.282"/>
      <position kp="8.0"/>
    </default>
    <geom contype="0" conaffinity="0" condim="3"/>
    <default class="limb">
      <geom type="capsule" material="limb"/>
    </default>
    <default class="paw">
      <geom type="sphere" size="0.009" contype="1" conaffinity="0" condim="3" friction="1.0 0.005 0.0001" material="paw"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0.3 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <!-- carpet: sliding friction 1.0 (rubber paw on carpet); only the floor has conaffinity=1; priority 2 makes
         the floor's friction and softness those of the contact (mjxgait.terrain surfaces set them) -->
    <geom name="floor" type="plane" priority="2" size="0 0 0.05" material="carpet" contype="0" conaffinity="1" condim="3" friction="1.0 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.1149">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0.22 -0.45 0.2" xyaxes="0.91 0.41 0 -0.15 0.34 0.93"/>
      <!-- torso box collides with the floor only (a fallen robot lies on its belly) -->
      <geom name="torso" type="box" size="0.08 0.04 0.03" pos="0 0 0" mass="0.85" contype="1" conaffinity="0" material="shell"/>
      <geom name="head" type="sphere" size="0.035" pos="0.1 0 0.045" mass="0.15" contype="0" conaffinity="0" material="shell"/>
      <site name="rf_hip" pos="0.055 -0.048 0" size="0.006" rgba="1 0 0 0.6"/>
      <site name="lf_hip" pos="0.055 0.048 0" size="0.006" rgba="1 0 0 0.6"/>
      <site name="rh_hip" pos="-0.055 -0.048 0" size="0.006" rgba="1 0 0 0.6"/>
      <site name="lh_hip" pos="-0.055 0.048 0" size="0.006" rgba="1 0 0 0.6"/>
      <!-- right fore leg: canonical frame x_c = +1 x, y_c = -1 y; l1 = l2 = 74 mm -->
      <body name="rf_upper" pos="0.055 -0.048 0">
        <joint name="rf_rotator" class="rotator" axis="0 -1 0" range="-120 135"/>
        <joint name="rf_abductor" class="abductor" axis="-1 0 0" range="-15 93"/>
        <geom name="rf_upper" class="limb" fromto="0 0 0 0 0 -0.074" size="0.012" mass="0.06"/>
        <body name="rf_lower" pos="0 0 -0.074">
          <joint name="rf_knee" class="knee" axis="0 -1 0" range="-30 150"/>
          <geom name="rf_lower" class="limb" fromto="0 0 0 0 0 -0.065" size="0.0102" mass="0.03"/>
          <geom name="rf_paw" class="paw" pos="0 0 -0.074" mass="0.01"/>
          <site name="rf_paw" pos="0 0 -0.074" size="0.004" rgba="0 1 0 0.6"/>
        </body>
      </body>
      <!-- left fore leg: canonical frame x_c = +1 x, y_c = +1 y; l1 = l2 = 74 mm -->
      <body name="lf_upper" pos="0.055 0.048 0">
        <joint name="lf_rotator" class="rotator" axis="0 -1 0" range="-120 135"/>
        <joint name="lf_abductor" class="abductor" axis="1 0 0" range="-15 93"/>
        <geom name="lf_upper" class="limb" fromto="0 0 0 0 0 -0.074" size="0.012" mass="0.06"/>
        <body name="lf_lower" pos="0 0 -0.074">
          <joint name="lf_knee" class="knee" axis="0 -1 0" range="-30 150"/>
          <geom name="lf_lower" class="limb" fromto="0 0 0 0 0 -0.065" size="0.0102" mass="0.03"/>
          <geom name="lf_paw" class="paw" pos="0 0 -0.074" mass="0.01"/>
          <site name="lf_paw" pos="0 0 -0.074" size="0.004" rgba="0 1 0 0.6"/>
        </body>
      </body>
      <!-- right hind leg: canonical frame x_c = -1 x, y_c = -1 y; l1 = l2 = 74 mm -->
      <body name="rh_upper" pos="-0.055 -0.048 0">
        <joint name="rh_rotator" class="rotator" axis="0 1 0" range="-120 135"/>
        <joint name="rh_abductor" class="abductor" axis="-1 0 0" range="-15 93"/>
        <geom name="rh_upper" class="limb" fromto="0 0 0 0 0 -0.074" size="0.012" mass="0.06"/>
        <body name="rh_lower" pos="0 0 -0.074">
          <joint name="rh_knee" class="knee" axis="0 1 0" range="-30 150"/>
          <geom name="rh_lower" class="limb" fromto="0 0 0 0 0 -0.065" size="0.0102" mass="0.03"/>
          <geom name="rh_paw" class="paw" pos="0 0 -0.074" mass="0.01"/>
          <site name="rh_paw" pos="0 0 -0.074" size="0.004" rgba="0 1 0 0.6"/>
        </body>
      </body>
      <!-- left hind leg: canonical frame x_c = -1 x, y_c = +1 y; l1 = l2 = 74 mm -->
      <body name="lh_upper" pos="-0.055 0.048 0">
        <joint name="lh_rotator" class="rotator" axis="0 1 0" range="-120 135"/>
        <joint name="lh_abductor" class="abductor" axis="1 0 0" range="-15 93"/>
        <geom name="lh_upper" class="limb" fromto="0 0 0 0 0 -0.074" size="0.012" mass="0.06"/>
        <body name="lh_lower" pos="0 0 -0.074">
          <joint name="lh_knee" class="knee" axis="0 1 0" range="-30 150"/>
          <geom name="lh_lower" class="limb" fromto="0 0 0 0 0 -0.065" size="0.0102" mass="0.03"/>
          <geom name="lh_paw" class="paw" pos="0 0 -0.074" mass="0.01"/>
          <site name="lh_paw" pos="0 0 -0.074" size="0.004" rgba="0 1 0 0.6"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- position servos (classes rotator / abductor / knee above): kp 8.0 / 5.7 / 8.0 Nm/rad, no kv, torque limit +-0.8 Nm; ctrlrange = joint range -->
    <position name="rf_rotator" class="rotator" joint="rf_rotator"/>
    <position name="rf_abductor" class="abductor" joint="rf_abductor"/>
    <position name="rf_knee" class="knee" joint="rf_knee"/>
    <position name="lf_rotator" class="rotator" joint="lf_rotator"/>
    <position name="lf_abductor" class="abductor" joint="lf_abductor"/>
    <position name="lf_knee" class="knee" joint="lf_knee"/>
    <position name="rh_rotator" class="rotator" joint="rh_rotator"/>
    <position name="rh_abductor" class="abductor" joint="rh_abductor"/>
    <position name="rh_knee" class="knee" joint="rh_knee"/>
    <position name="lh_rotator" class="rotator" joint="lh_rotator"/>
    <position name="lh_abductor" class="abductor" joint="lh_abductor"/>
    <position name="lh_knee" class="knee" joint="lh_knee"/>
  </actuator>
  <keyframe>
    <!-- standing: every paw centre 106 mm straight below its hip (0.72 of the leg length), paws touching the floor (0.1 mm into it, so that MJX in float32 and native MuJoCo both see the contact at t = 0); the gait's body height (Table I 'body center x', 85-95 mm) is its own parameter: the switch ramps into it -->
    <key name="home" qpos="0 0 0.1149 1 0 0 0 -0.772431 0 1.544862 -0.772431 0 1.544862 -0.772431 0 1.544862 -0.772431 0 1.544862" ctrl="-0.772431 0 1.544862 -0.772431 0 1.544862 -0.772431 0 1.544862 -0.772431 0 1.544862"/>
  </keyframe>
  <sensor>
    <!-- paw-centre positions in the world frame -->
    <framepos name="rf_paw_pos" objtype="site" objname="rf_paw"/>
    <framepos name="lf_paw_pos" objtype="site" objname="lf_paw"/>
    <framepos name="rh_paw_pos" objtype="site" objname="rh_paw"/>
    <framepos name="lh_paw_pos" objtype="site" objname="lh_paw"/>
    <!-- MuJoCo's own contacts of each paw geom (number of active contacts, distance < 0): foot contact
         fractions of mjxgait.sim, the same on both backends -->
    <contact name="rf_paw_contact" geom1="rf_paw" num="1" data="found"/>
    <contact name="lf_paw_contact" geom1="lf_paw" num="1" data="found"/>
    <contact name="rh_paw_contact" geom1="rh_paw" num="1" data="found"/>
    <contact name="lh_paw_contact" geom1="lh_paw" num="1" data="found"/>
  </sensor>
</mujoco>
