"""Does the selection criterion pick the right checkpoint? Re-score every checkpoint over the full
evaluation (eval.duration_s, 10 s) and compare with what the run's own selection (eval.select.duration_s,
5 s by default) and the last checkpoint would have given.

    python -m studies.selection_check RUN_DIR [RUN_DIR ...]   # run dirs or sweep dirs

Per run it prints the checkpoint each criterion picks and that checkpoint's full-length score (the
same formula, gait_sweep.run.selection.checkpoint_score) and commands run to the end. Nothing in the run
directories is written: the comparison goes to stdout (and --json FILE).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

from analysis.render import markdown as md
from gait_sweep.run import rundir
from gait_sweep.run.evaluation import evaluate_checkpoint
from gait_sweep.run.rundir import SELECTION, checkpoints, load_run_config, read_selection
from gait_sweep.run.selection import checkpoint_score


@dataclass
class Pick:
    checkpoint: str
    full_score: float  # checkpoint_score over the full evaluation duration
    ran_full: int  # commands whose episodes all ran the full duration
    commands: int


@dataclass
class Comparison:
    run: str
    select_duration_s: float
    full_duration_s: float
    short: Pick  # the run's selection.json choice
    full: Pick  # the best checkpoint by the full-length score
    last: Pick


def compare(run_dir: Path) -> Comparison:
    cfg = load_run_config(run_dir)
    found = checkpoints(run_dir)
    chosen = read_selection(run_dir).chosen
    picks: dict[str, Pick] = {}
    for path in found:
        res = evaluate_checkpoint(cfg, path, cfg.eval.duration_s)
        picks[path.name] = Pick(path.name, checkpoint_score(res, cfg.eval.select.gait_weight),
                                res.commands_run_full, len(res.commands))
    best = max(reversed(list(picks.values())), key=lambda p: p.full_score)  # ties: the later one
    return Comparison(str(run_dir), cfg.eval.select.duration_s, cfg.eval.duration_s, picks[chosen], best,
                      picks[found[-1].name])


def _cell(p: Pick) -> str:
    return f"{p.checkpoint}, {p.full_score:.3f}, {p.ran_full}/{p.commands}"


def run_dirs(paths: list[Path]) -> list[Path]:
    """The runs under each path (a run or a sweep, rundir.run_dirs) that have made a selection."""
    return [d for p in paths for d in rundir.run_dirs(p) if (d / SELECTION).is_file()]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m studies.selection_check", description=__doc__.splitlines()[0])
    ap.add_argument("paths", type=Path, nargs="+")
    ap.add_argument("--json", type=Path, default=None, help="also write the comparisons here")
    args = ap.parse_args(argv)
    dirs = run_dirs(args.paths)
    if not dirs:
        print("error: no run directory with selection.json under " + " ".join(map(str, args.paths)), file=sys.stderr)
        sys.exit(2)
    results = []
    print("\n".join(md.head(["run", "short selection: ckpt, full score, ran full", "full-length selection",
                             "last checkpoint"])))
    for d in dirs:
        c = compare(d)
        results.append(c)
        print(md.row([d, _cell(c.short), _cell(c.full), _cell(c.last)]), flush=True)
    if args.json:
        args.json.write_text(json.dumps([asdict(c) for c in results], indent=2))


if __name__ == "__main__":
    main()
