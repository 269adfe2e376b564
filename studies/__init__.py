"""What runs simulations to answer a question about the method, beside the pipeline: the learning-quality
studies (rows of overrides trained, selected, evaluated and tabulated) and the check of checkpoint
selection against full-length re-scoring. They read and write run directories through gait_sweep and
tabulate through analysis; analysis itself never simulates."""
