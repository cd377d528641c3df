<mujoco model="simtwo_humanoid10_mipsd_1ms">
  <!-- simtwo_humanoid10_mipsd re-identified at 1 ms (issue 39; models/README.md "lima"): the MIPSD-like model -->
  <!-- (P servo + series-spring gearbox, no backlash, no omega_ref loop) with the geometry, torso mass, gearbox -->
  <!-- stiffness and keyframe interval of the search scripts/lima_reidentify_probe.py, so that the printed x0 stands -->
  <!-- 30 s at floor friction 0.6-2.0, steps at friction 1.0 (>= half of each sole's forward travel unloaded), walks -->
  <!-- about the paper's 0.089 m and is converged at this model's 1 ms (within 2 % of 0.5 ms). Written by that script's -->
  <!-- --write-model from lima_reidentify_probe_converged_state.json: thigh 0.06412, shank 0.06086, ankle_h 0.043654, hip_y 0.03881, foot_len 0.12825, foot_w 0.078487, foot_x -0.0030107, torso_x -0.0026876, torso_mass 0.36412, stiffness 47.374, interval 0.44653 -->
  <compiler angle="radian"/>

  <option timestep="0.001" integrator="implicitfast" iterations="8" ls_iterations="16">
    <flag eulerdamp="disable"/>
  </option>

  <size memory="1M" nkey="1"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>

  <default>
    <joint armature="0.00065" damping="0.243"/>
    <geom contype="0" conaffinity="0"/>
    <general forcerange="-1.5 1.5" input="pos" biastype="affine" gainprm="9.2" biasprm="0 -9.2"/>
    <default class="pitch">
      <joint axis="0 -1 0"/>
      <default class="pitch_gearbox">
        <joint stiffness="40" range="-30 30" armature="0" damping="0.05"/>
      </default>
    </default>
    <default class="roll">
      <joint axis="1 0 0"/>
      <default class="roll_gearbox">
        <joint stiffness="40" range="-30 30" armature="0" damping="0.05"/>
      </default>
    </default>
    <default class="limb">
      <geom type="capsule" material="limb"/>
    </default>
    <default class="foot">
      <geom size="0.0559 0.0377 0.005" type="box" contype="1" material="sole"/>
    </default>
  </default>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.42 0.42 0.44" rgb2="0.36 0.36 0.38" width="256" height="256"/>
    <material name="ground" texture="grid" texrepeat="8 8"/>
    <material name="shell" rgba="0.2 0.3 0.7 1"/>
    <material name="limb" rgba="0.25 0.25 0.27 1"/>
    <material name="sole" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" conaffinity="1" priority="2" material="ground"/>
    <light name="sun" pos="0 0 3" dir="0 0.287348 -0.957826" type="directional"/>
    <body name="torso" pos="0 0 0.25">
      <joint name="root" type="free" armature="0" damping="0"/>
      <geom name="torso" size="0.035 0.065 0.06" pos="-0.00268763 0 0" type="box" contype="1" mass="0.364115" material="shell"/>
      <geom name="head" size="0.03" pos="0 0 0.095" mass="0.08" material="shell"/>
      <geom name="left_arm" class="limb" size="0.016 0.055" pos="0 0.085 -0.005" mass="0.2"/>
      <geom name="right_arm" class="limb" size="0.016 0.055" pos="0 -0.085 -0.005" mass="0.2"/>
      <camera name="track" quat="0.762365 0.606623 0.140348 0.176381" pos="0.35 -0.7 0.1" mode="trackcom"/>
      <body name="left_thigh" pos="0 0.0388095 -0.075">
        <joint name="left_hip_roll" class="roll" range="-0.785398 0.785398"/>
        <joint name="left_hip_roll_gearbox" class="roll_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
        <joint name="left_hip_pitch" class="pitch" range="-1.5708 1.74533"/>
        <joint name="left_hip_pitch_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
        <geom name="left_thigh" class="limb" size="0.016 0.0320601" pos="0 0 -0.0320601" mass="0.13"/>
        <body name="left_shank" pos="0 0 -0.0641203">
          <joint name="left_knee" class="pitch" range="-2.26893 0.0872665"/>
          <joint name="left_knee_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
          <geom name="left_shank" class="limb" size="0.016 0.0304301" pos="0 0 -0.0304301" mass="0.11"/>
          <body name="left_ankle" pos="0 0 -0.0608602">
            <joint name="left_ankle_pitch" class="pitch" range="-1.39626 1.39626"/>
            <joint name="left_ankle_pitch_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
            <joint name="left_ankle_roll" class="roll" range="-0.785398 0.785398"/>
            <joint name="left_ankle_roll_gearbox" class="roll_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
            <geom name="left_foot" class="foot" size="0.0641258 0.0392434 0.005" pos="-0.00301073 0.003 -0.0386542" mass="0.07"/>
            <site name="left_sole" size="0.004" pos="-0.00301073 0.003 -0.0436542" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>
      <body name="right_thigh" pos="0 -0.0388095 -0.075">
        <joint name="right_hip_roll" class="roll" range="-0.785398 0.785398"/>
        <joint name="right_hip_roll_gearbox" class="roll_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
        <joint name="right_hip_pitch" class="pitch" range="-1.5708 1.74533"/>
        <joint name="right_hip_pitch_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
        <geom name="right_thigh" class="limb" size="0.016 0.0320601" pos="0 0 -0.0320601" mass="0.13"/>
        <body name="right_shank" pos="0 0 -0.0641203">
          <joint name="right_knee" class="pitch" range="-2.26893 0.0872665"/>
          <joint name="right_knee_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
          <geom name="right_shank" class="limb" size="0.016 0.0304301" pos="0 0 -0.0304301" mass="0.11"/>
          <body name="right_ankle" pos="0 0 -0.0608602">
            <joint name="right_ankle_pitch" class="pitch" range="-1.39626 1.39626"/>
            <joint name="right_ankle_pitch_gearbox" class="pitch_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
            <joint name="right_ankle_roll" class="roll" range="-0.785398 0.785398"/>
            <joint name="right_ankle_roll_gearbox" class="roll_gearbox" stiffness="47.3737" range="-0.523599 0.523599"/>
            <geom name="right_foot" class="foot" size="0.0641258 0.0392434 0.005" pos="-0.00301073 -0.003 -0.0386542" mass="0.07"/>
            <site name="right_sole" size="0.004" pos="-0.00301073 -0.003 -0.0436542" rgba="0 1 0 0.6"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <pair geom1="left_foot" geom2="right_foot" name="soles" solref="0.004"/>
    <pair geom1="left_foot" geom2="right_shank" name="left_foot_right_shank" solref="0.004"/>
    <pair geom1="left_shank" geom2="right_foot" name="right_foot_left_shank" solref="0.004"/>
    <pair geom1="left_shank" geom2="right_shank" name="shanks" solref="0.004"/>
  </contact>

  <actuator>
    <general name="left_hip_roll" class="roll" joint="left_hip_roll" ctrlrange="-0.785398 0.785398"/>
    <general name="left_hip_pitch" class="pitch" joint="left_hip_pitch" ctrlrange="-1.5708 1.74533"/>
    <general name="left_knee" class="pitch" joint="left_knee" ctrlrange="-2.26893 0.0872665"/>
    <general name="left_ankle_pitch" class="pitch" joint="left_ankle_pitch" ctrlrange="-1.39626 1.39626"/>
    <general name="left_ankle_roll" class="roll" joint="left_ankle_roll" ctrlrange="-0.785398 0.785398"/>
    <general name="right_hip_roll" class="roll" joint="right_hip_roll" ctrlrange="-0.785398 0.785398"/>
    <general name="right_hip_pitch" class="pitch" joint="right_hip_pitch" ctrlrange="-1.5708 1.74533"/>
    <general name="right_knee" class="pitch" joint="right_knee" ctrlrange="-2.26893 0.0872665"/>
    <general name="right_ankle_pitch" class="pitch" joint="right_ankle_pitch" ctrlrange="-1.39626 1.39626"/>
    <general name="right_ankle_roll" class="roll" joint="right_ankle_roll" ctrlrange="-0.785398 0.785398"/>
  </actuator>

  <sensor>
    <framepos objtype="site" objname="left_sole" name="left_sole_pos"/>
    <framepos objtype="site" objname="right_sole" name="right_sole_pos"/>
    <contact geom1="left_foot" name="left_foot_contact"/>
    <contact geom1="right_foot" name="right_foot_contact"/>
  </sensor>

  <custom>
    <numeric name="control_period" size="1" data="0.008"/>
  </custom>

  <keyframe>
    <key name="home" qpos="0 0 0.241463 1 0 0 0 0 0 0.174533 0 -0.436332 0 0.261799 0 0 0 0 0 0.174533 0 -0.453786 0 0.261799 0 0 0" ctrl="0 0.174533 -0.436332 0.261799 0 0 0.174533 -0.453786 0.261799 0"/>
  </keyframe>
</mujoco>
