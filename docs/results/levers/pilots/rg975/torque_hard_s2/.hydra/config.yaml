robot:
  total_mass: 44.9652
  base:
    mass: 19.2035
    com:
    - 0.0025
    - 0.0
    - 0.05021
    inertia:
      ixx: 0.217374
      iyy: 0.639559
      izz: 0.624031
      ixy: 0.0
      ixz: 0.0
      iyz: 0.0
    collision_hint: cylinder along x, radius 0.1, length 0.75, centred at the base
      origin (URDF collision shape)
  legs:
    LF:
      HAA:
        anchor:
        - 0.2999
        - 0.104
        - 0.0
        axis:
        - 1.0
        - 0.0
        - 0.0
        range:
        - -0.72
        - 0.49
        link_mass: 2.781
        link_com:
        - 0.35656
        - 0.12139
        - -0.00046
        link_inertia:
          ixx: 0.00329552
          iyy: 0.0049383
          izz: 0.00583295
          ixy: -4.4534e-05
          ixz: -9.79138e-05
          iyz: 0.000135809
      HFE:
        anchor:
        - 0.3598
        - 0.18781
        - 0.0
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 3.071
        link_com:
        - 0.35975
        - 0.21862
        - -0.2457
        link_inertia:
          ixx: 0.0299041
          iyy: 0.0295638
          izz: 0.00486109
          ixy: -4.42981e-05
          ixz: -9.44476e-05
          iyz: 0.00414246
      KFE:
        anchor:
        - 0.3598
        - 0.28811
        - -0.285
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 0.58842
        link_com:
        - 0.42105
        - 0.29357
        - -0.36566
        link_inertia:
          ixx: 0.00881038
          iyy: 0.0101612
          izz: 0.00154978
          ixy: 5.35718e-05
          ixz: 0.00181936
          iyz: -2.26534e-05
      foot_centre:
      - 0.44775
      - 0.30116
      - -0.60047
    RF:
      HAA:
        anchor:
        - 0.2999
        - -0.104
        - 0.0
        axis:
        - 1.0
        - 0.0
        - 0.0
        range:
        - -0.49
        - 0.72
        link_mass: 2.781
        link_com:
        - 0.35666
        - -0.12139
        - -0.00046
        link_inertia:
          ixx: 0.00329553
          iyy: 0.00494012
          izz: 0.00583477
          ixy: -4.50292e-05
          ixz: 0.000100005
          iyz: -0.000135809
      HFE:
        anchor:
        - 0.3598
        - -0.18781
        - 0.0
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 3.071
        link_com:
        - 0.35985
        - -0.21862
        - -0.2457
        link_inertia:
          ixx: 0.0299041
          iyy: 0.0295638
          izz: 0.00486109
          ixy: -4.43878e-05
          ixz: 0.000114793
          iyz: -0.00414244
      KFE:
        anchor:
        - 0.3598
        - -0.28811
        - -0.285
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 0.58842
        link_com:
        - 0.42105
        - -0.29357
        - -0.36566
        link_inertia:
          ixx: 0.00881038
          iyy: 0.0101612
          izz: 0.00154978
          ixy: -5.35718e-05
          ixz: 0.00181936
          iyz: 2.26534e-05
      foot_centre:
      - 0.44775
      - -0.30116
      - -0.60047
    LH:
      HAA:
        anchor:
        - -0.2999
        - 0.104
        - 0.0
        axis:
        - 1.0
        - 0.0
        - 0.0
        range:
        - -0.72
        - 0.49
        link_mass: 2.781
        link_com:
        - -0.35666
        - 0.12139
        - -0.00046
        link_inertia:
          ixx: 0.00329553
          iyy: 0.00494012
          izz: 0.00583477
          ixy: -4.50292e-05
          ixz: -0.000100005
          iyz: 0.000135809
      HFE:
        anchor:
        - -0.3598
        - 0.18781
        - 0.0
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 3.071
        link_com:
        - -0.35985
        - 0.21862
        - -0.2457
        link_inertia:
          ixx: 0.0299041
          iyy: 0.0295638
          izz: 0.00486109
          ixy: -4.43878e-05
          ixz: -0.000114793
          iyz: 0.00414244
      KFE:
        anchor:
        - -0.3598
        - 0.28811
        - -0.285
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 0.58842
        link_com:
        - -0.42105
        - 0.29357
        - -0.36566
        link_inertia:
          ixx: 0.00881038
          iyy: 0.0101612
          izz: 0.00154978
          ixy: -5.35718e-05
          ixz: -0.00181936
          iyz: -2.26534e-05
      foot_centre:
      - -0.44775
      - 0.30116
      - -0.60047
    RH:
      HAA:
        anchor:
        - -0.2999
        - -0.104
        - 0.0
        axis:
        - 1.0
        - 0.0
        - 0.0
        range:
        - -0.49
        - 0.72
        link_mass: 2.781
        link_com:
        - -0.35656
        - -0.12139
        - -0.00046
        link_inertia:
          ixx: 0.00329552
          iyy: 0.0049383
          izz: 0.00583295
          ixy: -4.4534e-05
          ixz: 9.79138e-05
          iyz: -0.000135809
      HFE:
        anchor:
        - -0.3598
        - -0.18781
        - 0.0
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 3.071
        link_com:
        - -0.35975
        - -0.21862
        - -0.2457
        link_inertia:
          ixx: 0.0299041
          iyy: 0.0295638
          izz: 0.00486109
          ixy: -4.42981e-05
          ixz: 9.44476e-05
          iyz: -0.00414246
      KFE:
        anchor:
        - -0.3598
        - -0.28811
        - -0.285
        axis:
        - 0.0
        - 1.0
        - 0.0
        range: null
        link_mass: 0.58842
        link_com:
        - -0.42105
        - -0.29357
        - -0.36566
        link_inertia:
          ixx: 0.00881038
          iyy: 0.0101612
          izz: 0.00154978
          ixy: 5.35718e-05
          ixz: -0.00181936
          iyz: 2.26534e-05
      foot_centre:
      - -0.44775
      - -0.30116
      - -0.60047
  foot:
    radius: 0.03
    friction: 0.8
  actuators:
    peak_torque: 80.0
    max_velocity: 20.0
    joint_damping: 1.0
  standing_pose:
    LF:
    - 0.0
    - 0.5236
    - -0.7854
    RF:
    - 0.0
    - 0.5236
    - -0.7854
    LH:
    - 0.0
    - -0.5236
    - 0.7854
    RH:
    - 0.0
    - -0.5236
    - 0.7854
    base_height: 0.56
  collision:
    base_radius: 0.1
    base_length: 0.75
    hip_radius: 0.07
    thigh_radius: 0.04
    shank_radius: 0.03
    shank_fraction: 0.6
  notes:
  - Knees form an X: front knees point backward, hind knees forward, in the standing
      pose above.
  - Only the feet need to collide with the floor for locomotion; collision shapes
    for base, thighs and shanks are needed to detect a wrong contact (a body part
    other than a foot touching the ground). Approximate them with capsules along each
    link; their size is a modelling choice, not a fact of the robot.
env:
  timestep: 0.01
  decimation: 2
  episode_length_s: 20.0
  backend: mujoco
  nthread: 1
  contact:
    solref:
    - 0.02
    - 1.0
    solimp:
    - 0.9
    - 0.95
    - 0.001
    - 0.5
    - 2.0
    cone: pyramidal
    impratio: 1.0
    condim: 3
    noslip_iterations: 2
  solver:
    solver: newton
    iterations: 8
    ls_iterations: 8
    tolerance: 1.0e-08
  command:
    vx:
    - 0.0
    - 3.0
    vy:
    - 0.0
    - 0.0
    yaw_rate:
    - 0.0
    - 0.0
    vx_levels: []
    curriculum:
      enabled: false
      start_max: 1.0
      step: 0.5
      threshold: 0.8
      gait_threshold: 0.0
    resample_s:
    - 3.0
    - 7.0
  init_joint_noise: 0.1
  init_velocity_noise: 0.1
  observe_heading: true
  gait_slots: []
control:
  mode: torque
  action_scale: 20.0
  kp: 80.0
  kd: 2.0
  action_clip: 4.0
  feedforward: none
  prior:
    kp: ${control.kp}
    kd: ${control.kd}
    schedule: exponential
    half_life_iterations: 50.0
    end_iteration: 300
    swing_flexion: 0.0
  torque_limit:
    start_fraction: 1.0
    end_iteration: 100
reward:
  name: tuned_torque
  weights:
    lin_vel: 130.0
    ang_vel: 10.0
    joint_torque: -10.0
    joint_speed: -10.0
    foot_clearance: -100.0
    foot_slip: -10.0
    smoothness: -0.01
    orientation: -1000.0
    air_time: 0.2
    z_acc: -0.02
    gait: 4.0
    swing_height: 0.0
    stray_touchdown: 0.0
  constants:
    c_v1: -10.0
    c_v2: -8.0
    c_w: -6.0
    c_tau: 0.0005
    c_vj: 0.003
    c_fcc: 0.1
    c_vf: 2.0
    c_sc: 0.04
    c_boc: 0.04
    c_atc: 2.0
    v_scale_dt: false
    foot_clearance_height: 0.1
    foot_clearance_form: product
    air_time_offset: 0.5
    air_time_limit: 1.5
    only_positive: true
    gait_form: exact
    gait_gate: tracking
    gait_gate_from_iteration: 0
    gait_gate_floor: 0.0
    gait_gate_ramp_iterations: 0
    gait_error_sigma: 0.25
    gait_error_form: transition
    gait_overlap_after_s: 0.0
    swing_height_target: 0.08
    swing_height_sigma: 0.01
  scale: 0.1
constraints:
  name: hard
  aborts:
  - wrong_contact
  - height
  - yaw_40
  - corridor
  height_below: 0.2
  height_above: 0.1
  corridor_x_min: -0.3
  corridor_y_max: 0.1
  grace_steps: 0
gait:
  name: rotary_gallop
  label: ''
  sequence:
  - - RH
  - - LH
  - - LF
  - - RF
  mode: clocked
  period_s: 0.3
  max_skip: 0
  max_state_s: 0.5
  gaits: []
  weights: []
  members: []
  adaptive:
    goal: 0.0
    floor: 0.1
    rate: 0.002
  stages: []
ppo:
  learning_rate: 0.0005
  gamma: 0.998
  num_learning_epochs: 4
  lam: 0.95
  clip_param: 0.2
  entropy_coef: 0.0
  num_mini_batches: 4
  schedule: adaptive
  desired_kl: 0.01
  value_loss_coef: 1.0
  max_grad_norm: 1.0
  use_clipped_value_loss: true
  init_noise_std: 1.0
  min_std: 0.0
  actor_hidden_dims:
  - 256
  - 128
  - 64
  critic_hidden_dims:
  - 256
  - 128
  - 64
  activation: elu
  obs_normalization: true
  actor_experts: 0
  actor_gate_hidden_dims:
  - 64
  actor_heads: false
  mixed_precision: false
  compile_mode: null
train:
  num_envs: 1024
  num_steps_per_env: 24
  max_iterations: 975
  save_interval: 50
  log_envs: 1
  algorithm: ppo
  distill:
    teachers: []
    learning_rate: 0.001
    num_learning_epochs: 2
    gradient_length: 4
    loss: mse
    noise_std: 0.05
    max_grad_norm: 1.0
  init_policy: ''
  extend_from: ''
eval:
  commands:
  - - 3.0
    - 0.0
    - 0.0
  - - 2.0
    - 0.0
    - 0.0
  - - 1.0
    - 0.0
    - 0.0
  speeds: null
  duration_s: 10.0
  num_envs: 5
  seed: 0
  standstill_first: true
  physics_timestep: 0.001
  energy: signed
  mcap: true
  min_distance_m: 0.05
  min_speed_fraction: 0.5
  aborts:
    name: final
    aborts:
    - wrong_contact
    - height
    - yaw_60
    height_below: 0.2
    height_above: 0.1
    corridor_x_min: -0.3
    corridor_y_max: 0.1
    grace_steps: 0
  select:
    criterion: score
    gait_weight: true
    duration_s: 5.0
seed: 2
device: cpu
torch_threads: 1
evaluate_after_training: true
analysis_report: true
