"""Tools around the runs: the throughput benchmark and the profiler of one training iteration."""
