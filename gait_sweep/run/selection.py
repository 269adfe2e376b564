"""Retrospective best-checkpoint selection (Section 5): "the best checkpoint is not always the final one".

Every checkpoint a run saved is rolled out through the evaluation protocol (the eval commands and the
final-evaluation aborts, for `eval.select.duration_s` per command) and scored by `checkpoint_score`;
the highest score wins (ties go to the later checkpoint). RUN_DIR/selection.json records the
criterion, every checkpoint's score and per-command numbers, and the chosen file.

    gait-sweep select RUN_DIR
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from gait_sweep.config import Config, ConfigError
from gait_sweep.mdp.rewards import MIN_JUDGED_SPEED
from gait_sweep.run.evaluation import evaluate_checkpoint
from gait_sweep.run.job import config_hash
from gait_sweep.run.outcome import EvalResult, ScoredCheckpoint, ScoredCommand, Selection
from gait_sweep.run.rundir import RunDirBusy, RunLock, checkpoints, load_run_config, write_selection
from gait_sweep.run.train import CheckpointError

SCORE_DOC = (f"mean over eval commands of survived fraction x max(0, 1 - |v_x - v_cmd| / max(|v_cmd|, {MIN_JUDGED_SPEED})) "
             "x gait-match fraction (runs with a reference gait, when eval.select.gait_weight)")


def checkpoint_score(result: EvalResult, gait_weight: bool) -> float:
    """The selection criterion, in [0, 1]: 1 = ran every command to the end at the commanded speed
    (and, with a gait, always in the desired contact set)."""
    per_command = []
    for r in result.commands:
        accuracy = max(0.0, 1.0 - abs(r.mean_forward_speed - r.vx) / max(abs(r.vx), MIN_JUDGED_SPEED))
        value = r.survived_fraction * accuracy
        if gait_weight and r.gait_match is not None:
            value *= r.gait_match
        per_command.append(value)
    return sum(per_command) / len(per_command)


def _scored(path: Path, score: float, result: EvalResult) -> ScoredCheckpoint:
    return ScoredCheckpoint(checkpoint=path.name, score=score, commands=[
        ScoredCommand(command=r.command, mean_forward_speed=r.mean_forward_speed, survived_fraction=r.survived_fraction,
                      abort_reasons=r.abort_reasons, gait_match=r.gait_match) for r in result.commands])


def select_checkpoint(cfg: Config, run_dir: Path) -> Selection:
    """Score the run's checkpoints, write RUN_DIR/selection.json and return it."""
    sel = cfg.eval.select
    found = checkpoints(run_dir)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model_*.pt checkpoint to select from")
    if sel.criterion == "last":
        selection = Selection(criterion=sel.criterion, duration_s=sel.duration_s, scored=[],
                              description="the last checkpoint", chosen=found[-1].name)
    else:
        scored, skipped = [], []
        best = (-1.0, None)
        for path in found:
            try:
                result = evaluate_checkpoint(cfg, path, sel.duration_s)
            except CheckpointError as exc:  # a truncated or foreign file: say so, score the others
                skipped.append(str(exc))
                continue
            score = checkpoint_score(result, sel.gait_weight)
            scored.append(_scored(path, score, result))
            if score >= best[0]:
                best = (score, path)
        if best[1] is None:
            raise CheckpointError(f"{run_dir}: no checkpoint could be loaded: " + "; ".join(skipped))
        selection = Selection(criterion=sel.criterion, duration_s=sel.duration_s, scored=scored,
                              description=SCORE_DOC, chosen=best[1].name, score=best[0], skipped=skipped or None)
    selection = dataclasses.replace(selection, config_hash=config_hash(cfg))
    write_selection(run_dir, selection)
    return selection


def print_selection(selection: Selection) -> None:
    for reason in selection.skipped or []:
        print(f"  skipped {reason}")
    for s in selection.scored:
        print(f"  {s.checkpoint:>16}: score {s.score:.3f}")
    score = f" (score {selection.score:.3f})" if selection.score is not None else ""
    print(f"chosen checkpoint: {selection.chosen}{score}; criterion: {selection.description}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="gait-sweep select", description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    args = ap.parse_args(argv)
    try:
        cfg = load_run_config(args.run_dir)
        with RunLock(args.run_dir):  # not beside the run's own job, nor another re-scoring
            print_selection(select_checkpoint(cfg, args.run_dir))
    except (ConfigError, FileNotFoundError, RunDirBusy) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
