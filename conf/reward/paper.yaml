# Eq. 4-14 verbatim, the weights of eq. 4 and the constants c_* in units of Delta t: the schema's
# defaults (gait_sweep/config/reward.py, RewardWeights and RewardConstants).
{}
