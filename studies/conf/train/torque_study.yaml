# The torque study's budget (studies/study.py --suite torque): 350 iterations = 8.6M
# samples (the train=grid budget), so a prior fading out by iteration 250 leaves 100 of pure torque.
max_iterations: 350
