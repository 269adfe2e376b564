# ANYmal C numbers from the robot's public description: ANYbotics' URDF (anymal_c_simple_description),
# as lumped into rigid links by MuJoCo Menagerie's anybotics_anymal_c model (base frame, joints at zero).
# Collision shapes of non-foot links are our modelling choice: see CollisionConfig in gait_sweep/config/robot.py.
total_mass: 44.9652
base:
  mass: 19.2035
  com: [0.0025, 0.0, 0.05021]
  inertia: {ixx: 0.217374, iyy: 0.639559, izz: 0.624031, ixy: 0, ixz: 0, iyz: 0}
  collision_hint: cylinder along x, radius 0.1, length 0.75, centred at the base origin (URDF collision shape)
legs:
  LF:
    HAA:   # joint LF_HAA driving link LF_HIP
      anchor: [0.2999, 0.104, 0.0]
      axis: [1.0, 0.0, 0.0]
      range: [-0.72, 0.49]
      link_mass: 2.781
      link_com: [0.35656, 0.12139, -0.00046]
      link_inertia: {ixx: 0.00329552, iyy: 0.0049383, izz: 0.00583295, ixy: -4.4534e-05, ixz: -9.79138e-05, iyz: 0.000135809}
    HFE:   # joint LF_HFE driving link LF_THIGH
      anchor: [0.3598, 0.18781, 0.0]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 3.071
      link_com: [0.35975, 0.21862, -0.2457]
      link_inertia: {ixx: 0.0299041, iyy: 0.0295638, izz: 0.00486109, ixy: -4.42981e-05, ixz: -9.44476e-05, iyz: 0.00414246}
    KFE:   # joint LF_KFE driving link LF_SHANK
      anchor: [0.3598, 0.28811, -0.285]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 0.58842
      link_com: [0.42105, 0.29357, -0.36566]
      link_inertia: {ixx: 0.00881038, iyy: 0.0101612, izz: 0.00154978, ixy: 5.35718e-05, ixz: 0.00181936, iyz: -2.26534e-05}
    foot_centre: [0.44775, 0.30116, -0.60047]   # centre of the foot sphere, rigidly on the shank
  RF:
    HAA:   # joint RF_HAA driving link RF_HIP
      anchor: [0.2999, -0.104, 0.0]
      axis: [1.0, 0.0, 0.0]
      range: [-0.49, 0.72]
      link_mass: 2.781
      link_com: [0.35666, -0.12139, -0.00046]
      link_inertia: {ixx: 0.00329553, iyy: 0.00494012, izz: 0.00583477, ixy: -4.50292e-05, ixz: 0.000100005, iyz: -0.000135809}
    HFE:   # joint RF_HFE driving link RF_THIGH
      anchor: [0.3598, -0.18781, 0.0]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 3.071
      link_com: [0.35985, -0.21862, -0.2457]
      link_inertia: {ixx: 0.0299041, iyy: 0.0295638, izz: 0.00486109, ixy: -4.43878e-05, ixz: 0.000114793, iyz: -0.00414244}
    KFE:   # joint RF_KFE driving link RF_SHANK
      anchor: [0.3598, -0.28811, -0.285]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 0.58842
      link_com: [0.42105, -0.29357, -0.36566]
      link_inertia: {ixx: 0.00881038, iyy: 0.0101612, izz: 0.00154978, ixy: -5.35718e-05, ixz: 0.00181936, iyz: 2.26534e-05}
    foot_centre: [0.44775, -0.30116, -0.60047]   # centre of the foot sphere, rigidly on the shank
  LH:
    HAA:   # joint LH_HAA driving link LH_HIP
      anchor: [-0.2999, 0.104, 0.0]
      axis: [1.0, 0.0, 0.0]
      range: [-0.72, 0.49]
      link_mass: 2.781
      link_com: [-0.35666, 0.12139, -0.00046]
      link_inertia: {ixx: 0.00329553, iyy: 0.00494012, izz: 0.00583477, ixy: -4.50292e-05, ixz: -0.000100005, iyz: 0.000135809}
    HFE:   # joint LH_HFE driving link LH_THIGH
      anchor: [-0.3598, 0.18781, 0.0]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 3.071
      link_com: [-0.35985, 0.21862, -0.2457]
      link_inertia: {ixx: 0.0299041, iyy: 0.0295638, izz: 0.00486109, ixy: -4.43878e-05, ixz: -0.000114793, iyz: 0.00414244}
    KFE:   # joint LH_KFE driving link LH_SHANK
      anchor: [-0.3598, 0.28811, -0.285]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 0.58842
      link_com: [-0.42105, 0.29357, -0.36566]
      link_inertia: {ixx: 0.00881038, iyy: 0.0101612, izz: 0.00154978, ixy: -5.35718e-05, ixz: -0.00181936, iyz: -2.26534e-05}
    foot_centre: [-0.44775, 0.30116, -0.60047]   # centre of the foot sphere, rigidly on the shank
  RH:
    HAA:   # joint RH_HAA driving link RH_HIP
      anchor: [-0.2999, -0.104, 0.0]
      axis: [1.0, 0.0, 0.0]
      range: [-0.49, 0.72]
      link_mass: 2.781
      link_com: [-0.35656, -0.12139, -0.00046]
      link_inertia: {ixx: 0.00329552, iyy: 0.0049383, izz: 0.00583295, ixy: -4.4534e-05, ixz: 9.79138e-05, iyz: -0.000135809}
    HFE:   # joint RH_HFE driving link RH_THIGH
      anchor: [-0.3598, -0.18781, 0.0]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 3.071
      link_com: [-0.35975, -0.21862, -0.2457]
      link_inertia: {ixx: 0.0299041, iyy: 0.0295638, izz: 0.00486109, ixy: -4.42981e-05, ixz: 9.44476e-05, iyz: -0.00414246}
    KFE:   # joint RH_KFE driving link RH_SHANK
      anchor: [-0.3598, -0.28811, -0.285]
      axis: [0.0, 1.0, 0.0]
      range: null      # unlimited
      link_mass: 0.58842
      link_com: [-0.42105, -0.29357, -0.36566]
      link_inertia: {ixx: 0.00881038, iyy: 0.0101612, izz: 0.00154978, ixy: 5.35718e-05, ixz: -0.00181936, iyz: 2.26534e-05}
    foot_centre: [-0.44775, -0.30116, -0.60047]   # centre of the foot sphere, rigidly on the shank
foot:
  radius: 0.03
  friction: 0.8          # sliding friction used by the Menagerie model
actuators:
  peak_torque: 80.0      # N*m, every joint (URDF effort limit; the ANYdrive 3 saturates near 120 N*m)
  max_velocity: 20.0     # rad/s, every joint, in one public URDF; another public URDF and a drive model give 7.5
  joint_damping: 1.0     # N*m*s/rad, the Menagerie model's passive damping
standing_pose:           # joint angles (HAA, HFE, KFE) of a nominal stance; base height with feet on the ground
  LF: [0.0, 0.5236, -0.7854]
  RF: [0.0, 0.5236, -0.7854]
  LH: [0.0, -0.5236, 0.7854]
  RH: [0.0, -0.5236, 0.7854]
  base_height: 0.56      # m; foot sphere centres then sit about 0.031 m above the floor
notes:
  - Knees form an X: front knees point backward, hind knees forward, in the standing pose above.
  - Only the feet need to collide with the floor for locomotion; collision shapes for base, thighs and shanks
    are needed to detect a wrong contact (a body part other than a foot touching the ground). Approximate
    them with capsules along each link; their size is a modelling choice, not a fact of the robot.
