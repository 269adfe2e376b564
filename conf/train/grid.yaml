# A grid budget: half the default's iterations, for the 36-job grid on a 2-core CPU.
max_iterations: 350
