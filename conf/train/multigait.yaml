# One policy for all gaits (gait=all): twice a train=grid job's budget, so the 6 trainings of the
# conditioned grid cost a third of the 36 per-gait trainings.
max_iterations: 700
