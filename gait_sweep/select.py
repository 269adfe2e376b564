"""Retrospective best-checkpoint selection (Section 5): "the best checkpoint is not always the final one".

Every checkpoint a run saved is rolled out through the evaluation protocol (the eval commands and the
final-evaluation aborts, for `eval.select.duration_s` per command) and scored by `checkpoint_score`;
the highest score wins (ties go to the later checkpoint). RUN_DIR/selection.json records the
criterion, every checkpoint's score and per-command numbers, and the chosen file.

    python -m gait_sweep.select RUN_DIR
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gait_sweep.config import Config, ConfigError
from gait_sweep.evaluate import evaluate_checkpoint, load_run_config, write_json
from gait_sweep.train import checkpoints

SCORE_DOC = ("mean over eval commands of survived fraction x max(0, 1 - |v_x - v_cmd| / max(|v_cmd|, 0.5)) "
             "x gait-match fraction (runs with a reference gait, when eval.select.gait_weight)")


def checkpoint_score(results: dict, gait_weight: bool) -> float:
    """The selection criterion, in [0, 1]: 1 = ran every command to the end at the commanded speed
    (and, with a gait, always in the desired contact set)."""
    per_command = []
    for r in results["commands"]:
        v_cmd = r["command"][0]
        accuracy = max(0.0, 1.0 - abs(r["mean_forward_speed"] - v_cmd) / max(abs(v_cmd), 0.5))
        value = r["survived_fraction"] * accuracy
        if gait_weight and "gait_match" in r:
            value *= r["gait_match"]
        per_command.append(value)
    return sum(per_command) / len(per_command)


def select_checkpoint(cfg: Config, run_dir: Path) -> dict:
    """Score the run's checkpoints, write RUN_DIR/selection.json and return its content."""
    sel = cfg.eval.select
    found = checkpoints(run_dir)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model_*.pt checkpoint to select from")
    record: dict = {"criterion": sel.criterion, "duration_s": sel.duration_s, "scored": []}
    if sel.criterion == "last":
        record["description"] = "the last checkpoint"
        chosen = found[-1]
    else:
        record["description"] = SCORE_DOC
        best = (-1.0, found[-1])
        for path in found:
            results = evaluate_checkpoint(cfg, path, sel.duration_s)
            score = checkpoint_score(results, sel.gait_weight)
            record["scored"].append({
                "checkpoint": path.name,
                "score": score,
                "commands": [{k: r[k] for k in ("command", "mean_forward_speed", "survived_fraction",
                                                "gait_match", "abort_reasons") if k in r}
                             for r in results["commands"]],
            })
            if score >= best[0]:
                best = (score, path)
        chosen = best[1]
        record["score"] = best[0]
    record["chosen"] = chosen.name
    write_json(Path(run_dir) / "selection.json", record)
    return record


def print_selection(record: dict) -> None:
    for s in record["scored"]:
        print(f"  {s['checkpoint']:>16}: score {s['score']:.3f}")
    score = f" (score {record['score']:.3f})" if "score" in record else ""
    print(f"chosen checkpoint: {record['chosen']}{score}; criterion: {record['description']}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m gait_sweep.select", description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    args = ap.parse_args(argv)
    try:
        cfg = load_run_config(args.run_dir)
    except (ConfigError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    print_selection(select_checkpoint(cfg, args.run_dir))


if __name__ == "__main__":
    main()
