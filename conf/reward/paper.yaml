# Eq. 4-14 verbatim: weights of eq. 4, constants c_* in units of Delta t.
name: paper
weights:
  lin_vel: 130.0
  ang_vel: 1.0
  joint_torque: -10.0
  joint_speed: -10.0
  foot_clearance: -100.0
  foot_slip: -100.0
  smoothness: -0.1
  orientation: -1000.0
  air_time: 0.2
  z_acc: -0.1
  gait: 0.5
constants:
  c_v1: -10.0
  c_v2: -4.0
  v_scale_dt: true
  c_w: -6.0
  c_tau: 0.0005
  c_vj: 0.003
  c_fcc: 0.1
  c_vf: 2.0
  c_sc: 0.04
  c_boc: 0.04
  c_atc: 2.0
  foot_clearance_height: 0.1
  foot_clearance_form: printed
  air_time_offset: 0.5
  air_time_limit: 1.5
  only_positive: false
  gait_form: exact
