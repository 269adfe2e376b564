"""Learning-quality studies: each lever against a pinned recipe, at one fixed budget, every seed.

A suite is a base experiment plus rows; every row is one multirun of `+experiment=<suite's base>`
(two seeds side by side) plus the row's own overrides, in SWEEP_ROOT/<row>. Rows already finished
are skipped (done.json), interrupted ones resume; `--only` runs a subset, `--table` only tabulates.

    python -m studies.study runs/study                  # the gait suite (docs/results/study.md): every row
    python -m studies.study runs/study --only baseline,heading
    python -m studies.study runs/torque --suite torque  # torque output's levers (docs/results/torque.md)
    python -m studies.study runs/study --table          # tabulate what has run (Markdown)
    python -m studies.study runs/torque_levers --suite torque_levers --only limit,resample --seeds 0,1,2
                                                         # (row, seed) jobs, two at a time
    python -m studies.study runs/torque --suite torque --table --figure docs/torque_curves.png

Suites:
  gait    gait=pace, soft, PD targets, train=study (studies/conf/experiment/study.yaml): the critic's scale,
          heading drift, commands, the gait reward, PPO's context (docs/results/study.md)
  torque  gait=trot, soft, torque output, train=torque_study (studies/conf/experiment/torque_study.yaml):
          the fading PD prior, torque-limit curriculum, update rate, action scale and noise (docs/results/torque.md)
  torque_levers  gait=trot, soft, control=torque of 2026-12-16, train=default, seeds 0-2
          (studies/conf/experiment/torque_levers.yaml): the levers towards 3 m/s (docs/results/torque.md)

Per seed the table gives the training curve's end (mean of the last 10 iterations: episode length,
velocity error over the 0-3 m/s commands, gait match, value loss, the shares of ended episodes that
ended on the height and yaw aborts) and the chosen checkpoint's 10 s
evaluation (gait match at 1 m/s, commands that ran 10 s of 3, speed at 1 and 2 m/s).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.load.paper import PAPER_COMMANDS
from analysis.load.sweep import Job, load_sweep
from analysis.render import markdown as md
from gait_sweep.config import STUDIES_SEARCHPATH
from gait_sweep.run import rundir

TAIL = 10  # iterations averaged at the end of a training curve
WALK_S = 5.0  # "learned to stay up": the mean training episode first lasts this long (s)


@dataclass(frozen=True)
class Row:
    name: str
    overrides: tuple[str, ...]
    lever: str  # what the row changes, for the table


GAIT_ROWS = (
    Row("baseline", (), "the 2026-12-12 recipe (pinned by +experiment=study): gamma 0.998, clipped value loss"),
    Row("heading", ("env.observe_heading=true",), "sin, cos of the yaw since the start in the observation"),
    Row("gamma_0.99", ("ppo.gamma=0.99",), "gamma 0.99 (value targets ~100x smaller horizon)"),
    Row("no_value_clip", ("ppo.use_clipped_value_loss=false",), "plain MSE value loss"),
    Row("vx_levels", ("env.command.vx_levels=[0,1,2,3]",), "vx drawn from {0, 1, 2, 3} m/s, not U[0, 3]"),
    Row("curriculum", ("env.command.curriculum.enabled=true",),
        "vx range grows from [0, 1] by 0.5 m/s, judged once per episode length"),
    Row("std_floor_0.2", ("ppo.min_std=0.2",), "action std floor 0.2 (raisimGymTorch)"),
    Row("gait_w4", ("reward.weights.gait=4.0",), "r_gg weight 4 (from 2)"),
    Row("reward_x0.1", ("reward.scale=0.1",), "every reward term x 0.1 (same optimum)"),
    Row("rollout_48", ("train.num_steps_per_env=48", "train.max_iterations=100", "train.save_interval=25"),
        "48 steps per env per iteration, half the iterations (same samples)"),
    Row("gamma_0.996", ("ppo.gamma=0.996",), "gamma 0.996 (raisimGymTorch's ANYmal runner)"),
    Row("max_state_0.3", ("gait.max_state_s=0.3",), "r_gg stops paying after 0.3 s in one state (from 0.5)"),
    Row("gait_w4_gated", ("reward.weights.gait=4.0", "reward.constants.gait_gate=tracking"),
        "r_gg weight 4, paid in proportion to eq. 5's tracking kernel"),
    Row("recipe", ("reward.scale=0.1", "env.observe_heading=true", "reward.weights.gait=4.0"),
        "the winners together: reward x 0.1, heading observation, r_gg weight 4"),
    Row("recipe_gated", ("reward.scale=0.1", "env.observe_heading=true", "reward.weights.gait=4.0",
                         "reward.constants.gait_gate=tracking"), "recipe with the r_gg tracking gate"),
    Row("gait_signed", ("reward.constants.gait_form=signed",), "r_gg per foot in [-1, 1]: a wrong foot costs"),
    Row("gait_per_foot", ("reward.constants.gait_form=per_foot",), "r_gg = fraction of feet in the desired state"),
)

PRIOR = ("control.prior.kp=80.0", "control.prior.kd=2.0")  # the PD gains of control=pd
TORQUE_ROWS = (
    Row("baseline", (), "pure torque from the start (the paper's action space as-is)"),
    Row("prior", PRIOR, "fading PD prior kp 80, kd 2 under the torque, beta halves every 50 it, 0 from it 250"),
    Row("prior_linear", (*PRIOR, "control.prior.schedule=linear"), "the prior with beta falling linearly to 0 at 250"),
    Row("prior_feedforward", (*PRIOR, "control.feedforward=stance"), "the prior plus the stance-holding torque"),
    Row("prior_limit", (*PRIOR, "control.torque_limit.start_fraction=0.3", "control.torque_limit.end_iteration=150"),
        "the prior plus a torque limit growing 0.3 -> 1 x 80 N m by it 150"),
    Row("prior_100hz", (*PRIOR, "env.decimation=1"), "the prior with a 100 Hz policy (torque updated every 10 ms)"),
    Row("prior_scale10", (*PRIOR, "control.action_scale=10.0", "control.action_clip=8.0"),
        "the prior with 10 N m per unit action (from 20; clip keeps 80 N m)"),
    Row("prior_noise0.5", (*PRIOR, "ppo.init_noise_std=0.5"), "the prior with initial action std 0.5 (from 1)"),
    Row("feedforward", ("control.feedforward=stance",), "no prior, the stance-holding torque only"),
)


LIMIT = ("control.torque_limit.start_fraction=0.3", "control.torque_limit.end_iteration=150")
RESAMPLE = ("env.command.resample_s=[3.0,7.0]",)
TORQUE_RECIPE_ROWS = (
    Row("baseline", (), "control=torque of 2026-12-16: the fading prior, reward=tuned_torque, 650 iterations"),
    Row("limit", LIMIT, "plus a torque limit growing 0.3 -> 1 x 80 N m by it 150"),
    Row("resample", RESAMPLE, "plus a new command every 3-7 s within the episode"),
    Row("limit_resample", (*LIMIT, *RESAMPLE), "the limit curriculum and the within-episode commands"),
    Row("curriculum", ("env.command.curriculum.enabled=true",),
        "plus the speed curriculum: vx range grows from [0, 1] by 0.5 m/s"),
    Row("long", ("train.max_iterations=1300",), "twice the budget (1300 iterations)"),
    Row("paper_reward", ("reward=paper",), "the paper's reward weights and constants (reward=paper) for tuned_torque"),
    Row("resample_paper_reward", (*RESAMPLE, "reward=paper"),
        "the torque grid's recipe (resample) under the paper's reward (reward=paper) for tuned_torque"),
)


@dataclass(frozen=True)
class Suite:
    experiment: str  # studies/conf/experiment/<experiment>.yaml: the pinned base every row starts from
    rows: tuple[Row, ...]


SUITES = {"gait": Suite("study", GAIT_ROWS), "torque": Suite("torque_study", TORQUE_ROWS),
          "torque_levers": Suite("torque_levers", TORQUE_RECIPE_ROWS)}


def study_command(experiment: str, *overrides: str) -> list[str]:
    """The multirun of one study row: the study configs on Hydra's search path, the pinned base."""
    return [sys.executable, "-m", "gait_sweep", "-m", STUDIES_SEARCHPATH, f"+experiment={experiment}", *overrides]


def run_row(root: Path, row: Row, extra: tuple[str, ...] = (), experiment: str = "study") -> int:
    """One row's multirun (both seeds); `extra` overrides go last (e.g. train=smoke in tests)."""
    cmd = study_command(experiment, *row.overrides, *extra, f"hydra.sweep.dir={root / row.name}")
    print("$ " + " ".join(cmd), flush=True)
    with open(root / f"{row.name}.log", "a") as out:
        return subprocess.call(cmd, stdout=out, stderr=subprocess.STDOUT)


def run_queue(root: Path, rows, seeds: list[int], workers: int, extra: tuple[str, ...] = (),
              experiment: str = "study") -> dict[tuple[str, int], int]:
    """Every (row, seed) as its own one-job multirun, `workers` at a time (row by row, seed by seed), so
    that no core idles when a row has an odd number of seeds. Each job lands where the row's multirun
    would put it (ROOT/<row>/<its overrides>), so tables, resumes and skips see one sweep per row.
    Returns each job's exit status."""
    from concurrent.futures import ThreadPoolExecutor

    def one(row: Row, seed: int) -> int:
        cmd = study_command(experiment, *row.overrides, *extra, f"seed={seed}", "hydra/launcher=basic",
                            f"hydra.sweep.dir={root / row.name}")
        print("$ " + " ".join(cmd), flush=True)
        with open(root / f"{row.name}.seed{seed}.log", "a") as out:
            return subprocess.call(cmd, stdout=out, stderr=subprocess.STDOUT)

    jobs = [(row, seed) for row in rows for seed in seeds]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        codes = list(pool.map(lambda job: one(*job), jobs))
    return {(row.name, seed): rc for (row, seed), rc in zip(jobs, codes)}


def _tail(series, n: int = TAIL) -> float | None:
    return float(np.mean(series.values[-n:])) if series is not None and len(series) else None


def _seconds(steps, job: Job):
    """Policy steps (a number or a series) as seconds: rows at another policy rate (env.decimation)
    compare in time."""
    return steps * job.policy_dt if steps is not None else None


def _first_reaching(job: Job, s: dict, seconds: float) -> int | None:
    lengths = s.get("Train/mean_episode_length")
    if lengths is None:
        return None
    hit = lengths[_seconds(lengths, job) >= seconds]
    return int(hit.index[0]) if len(hit) else None


# TensorBoard names each writer's file events.out.tfevents.<unix time>.<host>.<pid>.<n>[.suffix]
_EVENTS = re.compile(r"events\.out\.tfevents\.(\d+)\.(.+)\.(\d+)\.(\d+)(\.[a-z]+)?$")


def sittings(run_dir: Path) -> list[tuple[float, float]]:
    """(start, end) unix times of each process that trained the run: one per sitting, more than one
    when the job was interrupted and resumed (each start writes its own event files)."""
    spans: dict[tuple[str, str], list[float]] = {}
    for f in run_dir.glob("events.out.tfevents.*"):
        m = _EVENTS.match(f.name)
        if m:
            span = spans.setdefault((m.group(2), m.group(3)), [float("inf"), 0.0])
            span[0] = min(span[0], float(m.group(1)))
            span[1] = max(span[1], f.stat().st_mtime)
    return sorted((a, b) for a, b in spans.values())


def _wall_minutes(job: Job) -> tuple[float | None, int]:
    """A job's wall time in minutes (a resumed job's: the sum of its sittings) and its sittings."""
    spans = sittings(job.dir)
    if len(spans) > 1:
        return sum(b - a for a, b in spans) / 60, len(spans)
    try:
        start = json.loads((job.dir / rundir.RUN_RECORD).read_text())["started"]
        end = json.loads((job.dir / rundir.DONE).read_text())["finished"]
    except (OSError, KeyError, json.JSONDecodeError):
        return None, len(spans)
    return (rundir.parse_timestamp(end) - rundir.parse_timestamp(start)) / 60, 1


@dataclass
class SeedResult:
    row: str
    seed: int
    ep_len_s: float | None  # mean training episode length (s) over the last TAIL iterations
    vel_err: float | None
    train_match: float | None
    value_loss: float | None
    ends_height: float | None  # share of the training episodes ending on the height abort (eq. 17)
    ends_yaw: float | None  # ... on the yaw abort (eq. 18)
    walk_it: int | None  # first iteration whose mean training episode lasted WALK_S (None: never)
    match_1: float | None  # evaluation: gait match at 1 m/s
    ran_10s: int  # evaluation commands that ran their full duration
    commands: int
    speeds: dict[float, float]  # commanded vx -> mean forward speed
    chosen: str
    minutes: float | None
    sittings: int  # 1, or how many times the job was started (interrupted and resumed)


def seed_results(root: Path, row: Row) -> list[SeedResult]:
    from analysis.load.trainlog import scalars

    d = root / row.name
    if not d.is_dir():
        return []
    out = []
    for job in load_sweep(d).jobs:
        s = scalars(job.dir)
        ev = job.eval
        minutes, n_sittings = _wall_minutes(job)
        out.append(SeedResult(
            row=row.name, seed=job.seed, ep_len_s=_seconds(_tail(s.get("Train/mean_episode_length")), job),
            vel_err=_tail(s.get("Metrics/lin_vel_error")), train_match=_tail(s.get("Metrics/gait_match")),
            value_loss=_tail(s.get("Loss/value")), ends_height=_tail(s.get("Episode_Termination/height")),
            ends_yaw=_tail(s.get("Episode_Termination/yaw_60")), walk_it=_first_reaching(job, s, WALK_S),
            match_1=ev.at(1.0).gait_match if ev and ev.at(1.0) else None,
            ran_10s=ev.commands_run_full if ev else 0, commands=len(ev.commands) if ev else 0,
            speeds={c.vx: c.mean_forward_speed for c in ev.commands} if ev else {},
            chosen=Path(ev.checkpoint).stem if ev else "-", minutes=minutes, sittings=n_sittings,
        ))
    return sorted(out, key=lambda r: r.seed)


def _f(x: float | None, fmt: str = ".2f") -> str:
    return format(x, fmt) if x is not None else "-"


def _mean(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def summary(root: Path, rows) -> str:
    """One line per row: seed means of the training curve's end, and each seed's evaluation."""
    lines = md.head(["row", "lever", "seeds", "train ep len (s)", "train vel err (m/s)", "train gait match",
                     "train ends on yaw", "eval match @1 m/s (per seed)", "commands run 10 s"])
    for row in rows:
        res = seed_results(root, row)
        if not res:
            continue
        per_seed = ", ".join(_f(r.match_1) for r in res)
        ran = f"{sum(r.ran_10s for r in res)}/{sum(r.commands for r in res)}"
        lines.append(md.row([row.name, row.lever, len(res), _f(_mean(r.ep_len_s for r in res), ".1f"),
                             _f(_mean(r.vel_err for r in res), ".3f"), _f(_mean(r.train_match for r in res)),
                             _f(_mean(r.ends_yaw for r in res)), per_seed, ran]))
    return "\n".join(lines)


def table(root: Path, rows) -> str:
    lines = md.head(["row", "seed", "train ep len (s)", "train vel err (m/s)", "train gait match", "value loss",
                     "train ends: height / yaw", f"ep >= {WALK_S:g} s at it", "chosen", "eval match @1 m/s", "ran 10 s",
                     "vx @1 / @2 / @3 m/s", "job min"])
    for row in rows:
        for r in seed_results(root, row):
            speeds = " / ".join(_f(r.speeds.get(v)) for v in sorted(c[0] for c in PAPER_COMMANDS))
            minutes = _f(r.minutes, ".1f") + (f" ({r.sittings} sittings)" if r.sittings > 1 else "")
            lines.append(md.row([row.name, r.seed, _f(r.ep_len_s, ".1f"), _f(r.vel_err, ".3f"), _f(r.train_match),
                                 _f(r.value_loss, ".0f"), f"{_f(r.ends_height)} / {_f(r.ends_yaw)}",
                                 r.walk_it if r.walk_it is not None else "never", r.chosen, _f(r.match_1),
                                 f"{r.ran_10s}/{r.commands}", speeds, minutes]))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m studies.study", description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="where the rows' sweeps go, e.g. runs/study")
    ap.add_argument("--suite", default="gait", choices=list(SUITES), help="which study (default: gait)")
    ap.add_argument("--only", default="", help="comma-separated row names (default: all)")
    ap.add_argument("--table", action="store_true", help="only tabulate the rows found under ROOT")
    ap.add_argument("--figure", type=Path, default=None,
                    help="also draw the rows' training curves (every seed) into this PNG")
    ap.add_argument("--seeds", default="",
                    help="comma-separated seeds: run every (row, seed) as its own job in a queue of --workers "
                         "(default: each row's multirun over its experiment's seeds)")
    ap.add_argument("--workers", type=int, default=2, help="jobs side by side with --seeds (default 2)")
    ap.add_argument("overrides", nargs="*", help="extra Hydra overrides for every row (after the row's own)")
    args = ap.parse_intermixed_args(argv)
    suite = SUITES[args.suite]
    known = {r.name: r for r in suite.rows}
    names = [n for n in args.only.split(",") if n] or list(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        print(f"error: unknown {args.suite} study rows {unknown}; rows are {list(known)}", file=sys.stderr)
        sys.exit(2)
    rows = [known[n] for n in names]
    if not args.table and args.seeds:
        args.root.mkdir(parents=True, exist_ok=True)
        codes = run_queue(args.root, rows, [int(x) for x in args.seeds.split(",")], args.workers,
                          tuple(args.overrides), suite.experiment)
        for (name, seed), rc in codes.items():
            if rc != 0:
                print(f"row {name} seed {seed}: exit status {rc} (see {args.root / name}.seed{seed}.log)",
                      file=sys.stderr)
    elif not args.table:
        args.root.mkdir(parents=True, exist_ok=True)
        for row in rows:
            rc = run_row(args.root, row, tuple(args.overrides), suite.experiment)
            if rc != 0:
                print(f"row {row.name}: exit status {rc} (see {args.root / row.name}.log)", file=sys.stderr)
    print(summary(args.root, rows) + "\n\n" + table(args.root, rows))
    if args.figure is not None:
        from analysis.studycurves import curves_figure

        drawn = curves_figure([args.root / r.name for r in rows], args.figure,
                              f"{args.suite} study ({suite.experiment}): training curves, every seed")
        print(f"\nfigure: {drawn}" if drawn else "\nfigure: nothing logged yet", file=sys.stderr)


if __name__ == "__main__":
    main()
