# Eq. 4's terms and weights, with the constants changed where the printed ones do not train; every
# term x 0.1 (the critic fits its targets sooner), r_gg paid in proportion to tracking, and the costs
# that swamp an exploring policy (foot slip, smoothness, z_acc) lowered.
name: tuned
scale: 0.1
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
constants:
  c_v1: -10.0
  c_v2: -5.0
  v_scale_dt: false
  c_w: -6.0
  c_tau: 0.0005
  c_vj: 0.003
  c_fcc: 0.1
  c_vf: 2.0
  c_sc: 0.04
  c_boc: 0.04
  c_atc: 2.0
  foot_clearance_height: 0.1
  foot_clearance_form: product
  air_time_offset: 0.5
  air_time_limit: 1.5
  only_positive: true
  gait_form: exact
  gait_gate: tracking
