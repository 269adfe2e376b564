"""A finished run in TensorBoard: its composed config as text, and its settings as hparams beside the
evaluation's final metrics, so the HParams tab compares the jobs of a grid (each job directory is
one session; point TensorBoard at the sweep directory). Runs made before this was written get it with
`gait-sweep tb-summary RUN_OR_SWEEP_DIR`.

Metrics, per evaluation command (`vx<v>` is its forward speed): `eval/vx<v>/speed_error` (m/s),
`eval/vx<v>/success` (fraction of episodes that ran the full duration without standing, as in the
tables), `eval/vx<v>/gait_match` (with a reference gait) and `eval/vx<v>/cot_<energy>` (each energy
definition, over the successes, where defined); and `eval/success` over all commands.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import yaml

from gait_sweep.config import Config, config_json
from gait_sweep.run.job import not_hashed
from gait_sweep.run.outcome import EvalResult

# how a job runs, not what it computes (what the config hash leaves out: job.not_hashed), and the
# robot's model facts, which no sweep varies
SKIPPED = ("robot", *not_hashed())


def hparams_of(cfg: Config) -> dict[str, float | int | str | bool]:
    """Every setting of the config as a flat `group.field` -> scalar map (lists as their JSON text)."""
    out: dict[str, float | int | str | bool] = {}

    def walk(node: dict, prefix: str) -> None:
        for key, value in node.items():
            name = f"{prefix}{key}"
            if name in SKIPPED:
                continue
            if isinstance(value, dict):
                walk(value, name + ".")
            elif isinstance(value, (bool, int, float, str)):
                out[name] = value
            else:
                out[name] = json.dumps(value)

    walk(dataclasses.asdict(cfg), "")
    return out


def metrics_of(result: EvalResult) -> dict[str, float]:
    out: dict[str, float] = {}
    fraction = result.speed_fraction
    for c in result.commands:
        key = f"eval/vx{c.command[0]:g}"
        out[f"{key}/speed_error"] = c.mean_tracking_error
        out[f"{key}/success"] = len(c.tracked(fraction)) / c.episodes
        if c.gait_match is not None:
            out[f"{key}/gait_match"] = c.gait_match
        for energy in c.cot:
            cot = c.tracked_cot(energy, fraction)
            if cot is not None:
                out[f"{key}/cot_{energy}"] = cot
    successes = sum(len(c.tracked(fraction)) for c in result.commands)
    out["eval/success"] = successes / max(1, sum(c.episodes for c in result.commands))
    return out


def write_run_summary(run_dir: Path, cfg: Config, result: EvalResult, step: int) -> None:
    """Append the config text, the hparams and the metrics (at training step `step`) to run_dir's
    TensorBoard events, in an event file of their own."""
    from torch.utils.tensorboard import SummaryWriter
    from torch.utils.tensorboard.summary import hparams

    metrics = metrics_of(result)
    writer = SummaryWriter(log_dir=str(run_dir), filename_suffix=".summary")
    try:
        text = yaml.safe_dump(json.loads(config_json(cfg)), sort_keys=False)
        writer.add_text("config", "    " + text.replace("\n", "\n    "), step)  # indented: Markdown code
        for summary in hparams(hparams_of(cfg), metrics):
            writer.file_writer.add_summary(summary, step)
        for name, value in metrics.items():
            writer.add_scalar(name, value, step)
    finally:
        writer.close()


def main(argv: list[str] | None = None) -> None:
    """`gait-sweep tb-summary RUN_OR_SWEEP_DIR`: add the summary to finished runs made before
    runs wrote it (from their eval.json; a run that has one is left alone)."""
    import argparse
    import sys

    from gait_sweep.run.rundir import CONFIG, EVAL_JSON, load_run_config, read_eval, run_dirs

    ap = argparse.ArgumentParser(prog="gait-sweep tb-summary", description=main.__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="a run directory or a sweep directory")
    root = ap.parse_args(argv).root
    runs = run_dirs(root)
    if not runs:
        print(f"error: {root}: not a gait_sweep run or sweep directory (no {CONFIG})", file=sys.stderr)
        sys.exit(2)
    for run in runs:
        if not (run / EVAL_JSON).is_file() or list(run.glob("events.out.tfevents.*.summary")):
            continue
        cfg = load_run_config(run)
        write_run_summary(run, cfg, read_eval(run / EVAL_JSON), step=cfg.train.max_iterations - 1)
        print(f"{run}: summary written")


if __name__ == "__main__":
    main()
