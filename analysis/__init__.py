"""Tables 2-3, Figures 2-4 and a report from a sweep's logged runs, without simulating anything.

    python -m analysis SWEEP_DIR [--energy positive] [--success speed:0.1] [--source mcap]

Data flows load -> compute -> render, through typed records and pandas tables:

    load     sweep.py (a sweep's jobs with their typed configs, the missing and damaged ones),
             results.py (one row per evaluated episode, from eval.json or recomputed from eval.mcap),
             trainlog.py (TensorBoard scalars)
    compute  tables.py (cells of Tables 2-3, per-seed gait match, named gaits), speedcurve.py (CoT
             against speed, minima, crossovers), targets.py (the quality targets), policies.py,
             action_space.py, three_way.py (comparisons across runs)
    render   markdown.py (every Markdown table), tables.py (Markdown, LaTeX, HTML), figures.py,
             studycurves.py, animation.py, page.py (HTML), report.py (all of it in one place)

paper.py holds the paper's numbers and the names tables use; callback.py builds the report when a
Hydra multirun ends. Nothing here imports the env, training, selection or evaluation (a test checks).
"""
