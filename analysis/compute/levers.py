"""A lever table: for each lever (a sweep), gait row and seed, what the chosen policy does at each of
the paper's commands, and each (lever, gait)'s verdict against the gait targets.

Per (lever, gait, seed, command), over that command's evaluated episodes: the mean gait match, the gait
the footfalls name most often (Hildebrand's scheme), how many episodes ran the full duration, the mean
forward speed and its error against the command (episodes that ran), and the mean CoT (episodes that
ran, CoT defined). The verdict counts the seeds that meet every target of GaitTargets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.compute.cells import commonest
from analysis.compute.targets import TORQUE
from analysis.load.paper import NO_REFERENCE

SEED_COLUMNS = ["lever", "gait", "seed", "vx_cmd", "episodes", "ran", "gait_match", "runs_gait", "speed",
                "speed_error", "cot", "cot_n"]


@dataclass(frozen=True)
class GaitTargets:
    """What a seed must do for its gait to count as formed (issue targets of the torque grid)."""

    match_speed: float = TORQUE.match_speed  # m/s: where the gait match is judged
    match: float = 0.75
    named_speeds: int = 2  # of the commands: the classifier names the commanded gait at this many
    ran_share: float = 0.9  # of the seed's episodes that run the full duration
    speed_tolerances: tuple[tuple[float, float], ...] = TORQUE.speed_tolerances


def footfall_sampling(episodes: pd.DataFrame) -> dict[float | None, list[str]]:
    """The jobs by the interval their footfalls were named at (footfall_sample_s; None: an evaluation
    from before it was recorded, named at the policy step)."""
    per_job = episodes.groupby("job", sort=False)["footfall_sample_s"].max()
    out: dict[float | None, list[str]] = {}
    for job, sample in per_job.items():
        out.setdefault(None if pd.isna(sample) else float(sample), []).append(str(job))
    return out


def seed_rows(episodes: pd.DataFrame) -> pd.DataFrame:
    """One row per (lever, gait, seed, command) of episodes that carry a `lever` column (SEED_COLUMNS)."""
    rows = []
    for (lever, gait, seed, vx), sel in episodes.groupby(["lever", "gait", "seed", "vx_cmd"], sort=False):
        ran = sel[sel["success"].astype(bool)]
        cot = ran["cot"].dropna().astype(float)
        named = commonest(sel["runs_gait"]) if "runs_gait" in sel else None
        speed = float(ran["mean_forward_speed"].mean()) if len(ran) else np.nan
        rows.append({"lever": lever, "gait": gait, "seed": int(seed), "vx_cmd": float(vx), "episodes": len(sel),
                     "ran": len(ran), "gait_match": float(sel["gait_match"].mean()), "runs_gait": named[0] if named else None,
                     "speed": speed, "speed_error": abs(speed - vx) / vx if len(ran) and vx else np.nan,
                     "cot": float(cot.mean()) if len(cot) else np.nan, "cot_n": len(cot)})
    return pd.DataFrame(rows, columns=SEED_COLUMNS)


def seed_verdicts(rows: pd.DataFrame, t: GaitTargets = GaitTargets()) -> pd.DataFrame:
    """Per (lever, gait, seed): each target met or not (None where it does not apply: the gait targets of
    the row without reference), and what missed."""
    tolerance = dict(t.speed_tolerances)
    out = []
    for (lever, gait, seed), r in rows.groupby(["lever", "gait", "seed"], sort=False):
        at = r[np.isclose(r["vx_cmd"], t.match_speed)]
        match = float(at["gait_match"].iloc[0]) if len(at) else np.nan
        named = int((r["runs_gait"] == gait).sum())
        ran = r["ran"].sum() / max(r["episodes"].sum(), 1)
        judged = r[r["vx_cmd"].isin(list(tolerance)) & (r["ran"] > 0)]
        slow = [f"{v:g} m/s {e:.0%}" for v, e in zip(judged["vx_cmd"], judged["speed_error"]) if e > tolerance[v]]
        # the row without reference has no gait to match or name: only its cells and speed are judged
        referenced = gait != NO_REFERENCE
        checks = {"match": match >= t.match if referenced else None,
                  "named": named >= t.named_speeds if referenced else None,
                  "ran": ran >= t.ran_share, "speed": not slow}
        misses = [f"match {match:.2f} < {t.match:.2f}"] if checks["match"] is False else []
        misses += [f"named {named}/{len(r)}"] if checks["named"] is False else []
        misses += [f"ran {ran:.0%}"] if not checks["ran"] else []
        misses += [f"speed off at {', '.join(slow)}"] if slow else []
        out.append({"lever": lever, "gait": gait, "seed": seed, **checks,
                    "met": all(c for c in checks.values() if c is not None), "misses": "; ".join(misses)})
    return pd.DataFrame(out)


def regressions(rows: pd.DataFrame, baseline: str, t: GaitTargets = GaitTargets()) -> pd.DataFrame:
    """Per (lever, gait, seed) of the gaits `baseline` ran too: the match at the judged speed against the
    baseline's (same seed, and its lowest seed), kept when it is no lower than the baseline's lowest
    seed: a lever must not take a gait that formed below the range it formed in."""
    at = rows[np.isclose(rows["vx_cmd"], t.match_speed)]
    base = at[at["lever"] == baseline].set_index(["gait", "seed"])["gait_match"]
    low = base.groupby(level="gait").min()
    out = []
    for r in at[(at["lever"] != baseline) & at["gait"].isin(low.index)].itertuples():
        same = base.get((r.gait, r.seed), np.nan)
        out.append({"lever": r.lever, "gait": r.gait, "seed": r.seed, "match": r.gait_match,
                    "baseline_same_seed": float(same), "baseline_low": float(low[r.gait]),
                    "kept": bool(r.gait_match >= low[r.gait])})
    return pd.DataFrame(out, columns=["lever", "gait", "seed", "match", "baseline_same_seed", "baseline_low", "kept"])
