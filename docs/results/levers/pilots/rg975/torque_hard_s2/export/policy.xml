<mujoco model="anymal_c">
  <compiler angle="radian"/>

  <option timestep="0.01" integrator="implicitfast" iterations="8" ls_iterations="8" noslip_iterations="2"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="0" conaffinity="0" friction="0.8"/>
    <light pos="0 0 3"/>
    <body name="base" pos="0 0 0.56">
      <inertial pos="0.0025 0 0.05021" quat="0.5 0.5 0.5 0.5" mass="19.2035" diaginertia="0.639559 0.624031 0.217374"/>
      <joint name="root" type="free"/>
      <geom name="base" size="0.1 0.375" quat="0.707107 0 -0.707107 0" type="cylinder" contype="0" conaffinity="0" mass="0"/>
      <site name="imu"/>
      <body name="LF_HIP" pos="0.2999 0.104 0">
        <inertial pos="0.05666 0.01739 -0.00046" quat="0.0451627 0.691223 0.0600882 0.718721" mass="2.781" diaginertia="0.00585729 0.00491868 0.00329081"/>
        <joint name="LF_HAA" range="-0.72 0.49" damping="1" axis="1 0 0" limited="true"/>
        <geom name="LF_HIP" size="0.07" pos="0.05666 0.01739 -0.00046" contype="0" conaffinity="0" mass="0"/>
        <body name="LF_THIGH" pos="0.0599 0.08381 0">
          <inertial pos="-5e-05 0.03081 -0.2457" quat="0.642731 0.0533906 -0.0606793 0.761817" mass="3.071" diaginertia="0.03025 0.0298943 0.00418465"/>
          <joint name="LF_HFE" damping="1" axis="0 1 0"/>
          <geom name="LF_THIGH" size="0.04 0.151067" pos="0 0.05015 -0.1425" quat="0.98572 0.16839 0 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
          <body name="LF_SHANK" pos="0 0.1003 -0.285">
            <inertial pos="0.06125 0.00546 -0.08066" quat="0.7201 -0.0812104 -0.0827027 0.68412" mass="0.58842" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="LF_KFE" damping="1" axis="0 1 0"/>
            <geom name="LF_SHANK" size="0.03 0.0983281" pos="0.026385 0.003915 -0.094641" quat="0.990581 0.0200971 -0.135444 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
            <geom name="LF_FOOT" size="0.03" pos="0.08795 0.01305 -0.31547" contype="0" conaffinity="0" friction="0.8" mass="0"/>
            <site name="LF_FOOT" pos="0.08795 0.01305 -0.31547"/>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.2999 -0.104 0">
        <inertial pos="0.05676 -0.01739 -0.00046" quat="-0.0601545 0.718995 -0.0451252 0.690935" mass="2.781" diaginertia="0.00585928 0.0049205 0.00329064"/>
        <joint name="RF_HAA" range="-0.49 0.72" damping="1" axis="1 0 0" limited="true"/>
        <geom name="RF_HIP" size="0.07" pos="0.05676 -0.01739 -0.00046" contype="0" conaffinity="0" mass="0"/>
        <body name="RF_THIGH" pos="0.0599 -0.08381 0">
          <inertial pos="5e-05 -0.03081 -0.2457" quat="0.639292 -0.0534159 0.0606669 0.764704" mass="3.071" diaginertia="0.0302511 0.0298933 0.00418451"/>
          <joint name="RF_HFE" damping="1" axis="0 1 0"/>
          <geom name="RF_THIGH" size="0.04 0.151067" pos="0 -0.05015 -0.1425" quat="0.98572 -0.16839 0 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
          <body name="RF_SHANK" pos="0 -0.1003 -0.285">
            <inertial pos="0.06125 -0.00546 -0.08066" quat="0.68412 -0.0827027 -0.0812104 0.7201" mass="0.58842" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="RF_KFE" damping="1" axis="0 1 0"/>
            <geom name="RF_SHANK" size="0.03 0.0983281" pos="0.026385 -0.003915 -0.094641" quat="0.990581 -0.0200971 -0.135444 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
            <geom name="RF_FOOT" size="0.03" pos="0.08795 -0.01305 -0.31547" contype="0" conaffinity="0" friction="0.8" mass="0"/>
            <site name="RF_FOOT" pos="0.08795 -0.01305 -0.31547"/>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.2999 0.104 0">
        <inertial pos="-0.05676 0.01739 -0.00046" quat="0.0451252 0.690935 0.0601545 0.718995" mass="2.781" diaginertia="0.00585928 0.0049205 0.00329064"/>
        <joint name="LH_HAA" range="-0.72 0.49" damping="1" axis="1 0 0" limited="true"/>
        <geom name="LH_HIP" size="0.07" pos="-0.05676 0.01739 -0.00046" contype="0" conaffinity="0" mass="0"/>
        <body name="LH_THIGH" pos="-0.0599 0.08381 0">
          <inertial pos="-5e-05 0.03081 -0.2457" quat="0.639292 0.0534159 -0.0606669 0.764704" mass="3.071" diaginertia="0.0302511 0.0298933 0.00418451"/>
          <joint name="LH_HFE" damping="1" axis="0 1 0"/>
          <geom name="LH_THIGH" size="0.04 0.151067" pos="0 0.05015 -0.1425" quat="0.98572 0.16839 0 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
          <body name="LH_SHANK" pos="0 0.1003 -0.285">
            <inertial pos="-0.06125 0.00546 -0.08066" quat="0.68412 0.0827027 0.0812104 0.7201" mass="0.58842" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="LH_KFE" damping="1" axis="0 1 0"/>
            <geom name="LH_SHANK" size="0.03 0.0983281" pos="-0.026385 0.003915 -0.094641" quat="0.990581 0.0200971 0.135444 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
            <geom name="LH_FOOT" size="0.03" pos="-0.08795 0.01305 -0.31547" contype="0" conaffinity="0" friction="0.8" mass="0"/>
            <site name="LH_FOOT" pos="-0.08795 0.01305 -0.31547"/>
          </body>
        </body>
      </body>
      <body name="RH_HIP" pos="-0.2999 -0.104 0">
        <inertial pos="-0.05666 -0.01739 -0.00046" quat="-0.0600882 0.718721 -0.0451627 0.691223" mass="2.781" diaginertia="0.00585729 0.00491868 0.00329081"/>
        <joint name="RH_HAA" range="-0.49 0.72" damping="1" axis="1 0 0" limited="true"/>
        <geom name="RH_HIP" size="0.07" pos="-0.05666 -0.01739 -0.00046" contype="0" conaffinity="0" mass="0"/>
        <body name="RH_THIGH" pos="-0.0599 -0.08381 0">
          <inertial pos="5e-05 -0.03081 -0.2457" quat="0.642731 -0.0533906 0.0606793 0.761817" mass="3.071" diaginertia="0.03025 0.0298943 0.00418465"/>
          <joint name="RH_HFE" damping="1" axis="0 1 0"/>
          <geom name="RH_THIGH" size="0.04 0.151067" pos="0 -0.05015 -0.1425" quat="0.98572 -0.16839 0 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
          <body name="RH_SHANK" pos="0 -0.1003 -0.285">
            <inertial pos="-0.06125 -0.00546 -0.08066" quat="0.7201 0.0812104 0.0827027 0.68412" mass="0.58842" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="RH_KFE" damping="1" axis="0 1 0"/>
            <geom name="RH_SHANK" size="0.03 0.0983281" pos="-0.026385 -0.003915 -0.094641" quat="0.990581 -0.0200971 0.135444 0" type="capsule" contype="0" conaffinity="0" mass="0"/>
            <geom name="RH_FOOT" size="0.03" pos="-0.08795 -0.01305 -0.31547" contype="0" conaffinity="0" friction="0.8" mass="0"/>
            <site name="RH_FOOT" pos="-0.08795 -0.01305 -0.31547"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <pair geom1="floor" geom2="base"/>
    <pair geom1="floor" geom2="LF_HIP"/>
    <pair geom1="floor" geom2="LF_THIGH"/>
    <pair geom1="floor" geom2="LF_SHANK"/>
    <pair geom1="floor" geom2="LF_FOOT" friction="0.8 0.8"/>
    <pair geom1="floor" geom2="RF_HIP"/>
    <pair geom1="floor" geom2="RF_THIGH"/>
    <pair geom1="floor" geom2="RF_SHANK"/>
    <pair geom1="floor" geom2="RF_FOOT" friction="0.8 0.8"/>
    <pair geom1="floor" geom2="LH_HIP"/>
    <pair geom1="floor" geom2="LH_THIGH"/>
    <pair geom1="floor" geom2="LH_SHANK"/>
    <pair geom1="floor" geom2="LH_FOOT" friction="0.8 0.8"/>
    <pair geom1="floor" geom2="RH_HIP"/>
    <pair geom1="floor" geom2="RH_THIGH"/>
    <pair geom1="floor" geom2="RH_SHANK"/>
    <pair geom1="floor" geom2="RH_FOOT" friction="0.8 0.8"/>
  </contact>

  <actuator>
    <general name="LF_HAA" joint="LF_HAA" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="LF_HFE" joint="LF_HFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="LF_KFE" joint="LF_KFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RF_HAA" joint="RF_HAA" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RF_HFE" joint="RF_HFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RF_KFE" joint="RF_KFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="LH_HAA" joint="LH_HAA" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="LH_HFE" joint="LH_HFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="LH_KFE" joint="LH_KFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RH_HAA" joint="RH_HAA" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RH_HFE" joint="RH_HFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
    <general name="RH_KFE" joint="RH_KFE" forcelimited="true" forcerange="-80 80" biastype="affine"/>
  </actuator>

  <sensor>
    <framepos objtype="site" objname="imu" name="base_pos"/>
    <framequat objtype="site" objname="imu" name="base_quat"/>
    <velocimeter site="imu" name="base_linvel"/>
    <framelinvel objtype="site" objname="imu" name="base_linvel_world"/>
    <gyro site="imu" name="base_gyro"/>
    <accelerometer site="imu" name="base_acc"/>
    <jointpos joint="LF_HAA" name="LF_HAA_pos"/>
    <jointpos joint="LF_HFE" name="LF_HFE_pos"/>
    <jointpos joint="LF_KFE" name="LF_KFE_pos"/>
    <jointpos joint="RF_HAA" name="RF_HAA_pos"/>
    <jointpos joint="RF_HFE" name="RF_HFE_pos"/>
    <jointpos joint="RF_KFE" name="RF_KFE_pos"/>
    <jointpos joint="LH_HAA" name="LH_HAA_pos"/>
    <jointpos joint="LH_HFE" name="LH_HFE_pos"/>
    <jointpos joint="LH_KFE" name="LH_KFE_pos"/>
    <jointpos joint="RH_HAA" name="RH_HAA_pos"/>
    <jointpos joint="RH_HFE" name="RH_HFE_pos"/>
    <jointpos joint="RH_KFE" name="RH_KFE_pos"/>
    <jointvel joint="LF_HAA" name="LF_HAA_vel"/>
    <jointvel joint="LF_HFE" name="LF_HFE_vel"/>
    <jointvel joint="LF_KFE" name="LF_KFE_vel"/>
    <jointvel joint="RF_HAA" name="RF_HAA_vel"/>
    <jointvel joint="RF_HFE" name="RF_HFE_vel"/>
    <jointvel joint="RF_KFE" name="RF_KFE_vel"/>
    <jointvel joint="LH_HAA" name="LH_HAA_vel"/>
    <jointvel joint="LH_HFE" name="LH_HFE_vel"/>
    <jointvel joint="LH_KFE" name="LH_KFE_vel"/>
    <jointvel joint="RH_HAA" name="RH_HAA_vel"/>
    <jointvel joint="RH_HFE" name="RH_HFE_vel"/>
    <jointvel joint="RH_KFE" name="RH_KFE_vel"/>

    <actuatorfrc actuator="LF_HAA" name="LF_HAA_torque"/>

    <actuatorfrc actuator="LF_HFE" name="LF_HFE_torque"/>

    <actuatorfrc actuator="LF_KFE" name="LF_KFE_torque"/>

    <actuatorfrc actuator="RF_HAA" name="RF_HAA_torque"/>

    <actuatorfrc actuator="RF_HFE" name="RF_HFE_torque"/>

    <actuatorfrc actuator="RF_KFE" name="RF_KFE_torque"/>

    <actuatorfrc actuator="LH_HAA" name="LH_HAA_torque"/>

    <actuatorfrc actuator="LH_HFE" name="LH_HFE_torque"/>

    <actuatorfrc actuator="LH_KFE" name="LH_KFE_torque"/>

    <actuatorfrc actuator="RH_HAA" name="RH_HAA_torque"/>

    <actuatorfrc actuator="RH_HFE" name="RH_HFE_torque"/>

    <actuatorfrc actuator="RH_KFE" name="RH_KFE_torque"/>
    <framepos objtype="site" objname="LF_FOOT" name="LF_foot_pos"/>
    <framepos objtype="site" objname="RF_FOOT" name="RF_foot_pos"/>
    <framepos objtype="site" objname="LH_FOOT" name="LH_foot_pos"/>
    <framepos objtype="site" objname="RH_FOOT" name="RH_foot_pos"/>
    <framelinvel objtype="site" objname="LF_FOOT" name="LF_foot_vel"/>
    <framelinvel objtype="site" objname="RF_FOOT" name="RF_foot_vel"/>
    <framelinvel objtype="site" objname="LH_FOOT" name="LH_foot_vel"/>
    <framelinvel objtype="site" objname="RH_FOOT" name="RH_foot_vel"/>
    <contact geom1="LF_FOOT" geom2="floor" data="found force" reduce="netforce" name="LF_foot_contact"/>
    <contact geom1="RF_FOOT" geom2="floor" data="found force" reduce="netforce" name="RF_foot_contact"/>
    <contact geom1="LH_FOOT" geom2="floor" data="found force" reduce="netforce" name="LH_foot_contact"/>
    <contact geom1="RH_FOOT" geom2="floor" data="found force" reduce="netforce" name="RH_foot_contact"/>
    <contact geom1="floor" name="floor_contacts"/>
  </sensor>

  <keyframe>
    <key name="stance" qpos="0 0 0.56 1 0 0 0 0 0.5236 -0.7854 0 0.5236 -0.7854 0 -0.5236 0.7854 0 -0.5236 0.7854"/>
  </keyframe>
</mujoco>
