# @package _global_
# PPO started from an exported policy's actor (train.init_policy), e.g. a distilled student fine-tuned
# with the rewards:
#   python -m gait_sweep train=finetune control=torque gait=all "gait.gaits=[trot,pace]" \
#       train.init_policy=REPORT/policies/JOB
# The exported policy acts in the plain action space, so torque output's fading PD prior is off.
train:
  max_iterations: 300
control:
  prior:
    kp: 0.0
    kd: 0.0
ppo:
  # the action noise a trained policy ends at here (Policy/mean_std 0.25 after 650 torque iterations),
  # so that exploring does not undo what the actor starts with
  init_noise_std: 0.25
