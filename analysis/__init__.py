"""Tables 2-3, Figures 2-4 and a report from a sweep's logged runs, without simulating anything.

    python -m analysis SWEEP_DIR [--energy positive] [--success speed:0.1] [--source mcap]

sweep.py finds the jobs (and the missing ones), results.py turns their eval.json or eval.mcap into
one row per episode, tables.py and figures.py render them, report.py puts it all in one place, and
callback.py builds the report when a Hydra multirun ends.
"""
