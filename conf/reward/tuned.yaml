# Eq. 4's terms and weights, with the constants changed where the printed ones do not train
# (docs/rewards.md has the measurements behind each change):
# - lin_vel: the error scale c_v2 is a plain 5 (1/(m/s)) instead of 4 Delta t, so LK(5 |v - v_des|)
#   falls from -0.25 at zero error to -0.235 at 0.1 m/s and -0.007 at 1 m/s; the printed scale keeps it
#   within 0.4% of -0.25 for any error up to 3 m/s and the policy learns to stand still. (With a plain
#   4, a 10% speed error cost only 4% of the term and the 100 Hz policy settled 10% slow at 1 m/s.)
# - ang_vel: weight 10 (from 1), so heading drift costs as much as the torque penalty.
# - foot_clearance: the product form (p_des - p)^2 |v_xy|; the printed (p_des - p)^2 - v^2, weighted
#   -100, pays the policy for swinging its feet fast.
# - foot_slip: weight -10 (from -100): at -100 an exploring policy's slipping feet cost ~30 per step,
#   five times the best tracking reward, and ending the episode early becomes the best policy.
# - smoothness: weight -0.01 (from -0.1): PD torque steps between policy steps are tens of N m.
# - only_positive: the per-step total is clipped at 0 (legged_gym's device), so ending an episode
#   early is never better than living; without it the policy learned to touch down its knees.
# - z_acc: weight -0.02 (from -0.1): a walking gait's vertical bounce otherwise dominates the sum.
# - gait (r_gg, eq. 15, exact form as printed): weight 4 (from 0.5), paid in proportion to eq. 5's
#   tracking kernel (gait_gate: tracking). Pace pilots, 1024 envs, 250 iterations: at 0.5 the training
#   gait match fell from 0.13 to 0.09; at 2 it rose to 0.28. The study (docs/study.md, 200 iterations,
#   2 seeds): weight 4 alone paces at 1 m/s and ignores faster commands; with the gate it tracks
#   (0.99 m/s at 1, 2.05-2.10 at 2) and paces. The per-foot form (gait_form: per_foot) was worse at 2
#   (0.11 at 120 it vs 0.16): it pays a four-foot stand half the reward, a local optimum for pace.
# - scale 0.1: every term x 0.1 (the same optimum). The critic's targets fall from ~1,000-2,000 to
#   ~100-200, which Adam and rsl-rl's clipped value loss (0.2 per update) fit ten times sooner: the
#   study's largest single gain (docs/study.md).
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
