# @package _global_
# One policy taught by per-gait ones (train.distill): DAgger from the exported policies given as
# train.distill.teachers, e.g.
#   python -m gait_sweep train=distill control=torque gait=all "gait.gaits=[trot,pace]" \
#       "train.distill.teachers=[REPORT/policies/JOB_A,REPORT/policies/JOB_B]"
# The teachers act in the plain action space, so torque output's fading PD prior is off.
train:
  algorithm: distill
  max_iterations: 300
control:
  prior:
    kp: 0.0
    kd: 0.0
