"""A lever table (analysis.compute.levers) in Markdown: one line per (lever, gait, seed) with each
command's match, named gait, episodes run, speed and CoT; then each (lever, gait)'s seeds that meet the
gait targets."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.load.paper import NO_REFERENCE
from analysis.render import markdown as md


def sampling_note(sampling: dict[float | None, list[str]]) -> str:
    """Which contacts the named gaits come from: a phase is known only to the interval they were sampled at."""
    def at(sample: float | None) -> str:
        return "at the policy step (evaluations written before the physics step's were kept)" if sample is None \
            else f"every {sample * 1000:g} ms"

    n = sum(len(jobs) for jobs in sampling.values())
    if len(sampling) == 1:
        return f"The named gaits come from the foot contacts {at(next(iter(sampling)))}, in all {n} jobs."
    parts = [f"{at(s)} in {len(jobs)} of {n} jobs" for s, jobs in sorted(sampling.items(), key=lambda x: x[0] or 1.0)]
    return "The named gaits come from the foot contacts " + "; ".join(parts) + "."


def _cell(r) -> str:
    named = str(r.runs_gait).replace("_", " ") if isinstance(r.runs_gait, str) else "-"
    speed = f"{r.speed:.2f} m/s" if np.isfinite(r.speed) else "no full run"
    cot = f", CoT {r.cot:.2f}" if np.isfinite(r.cot) else ""
    match = "no reference" if r.gait == NO_REFERENCE else f"{r.gait_match:.2f}"
    return f"{match} ({named}); ran {r.ran}/{r.episodes}; {speed}{cot}"


def seed_table(rows: pd.DataFrame, verdicts: pd.DataFrame) -> list[str]:
    speeds = sorted(set(rows["vx_cmd"]))
    met = {(v.lever, v.gait, v.seed): ("yes" if v.met else f"no: {v.misses}") for v in verdicts.itertuples()}
    out = md.head(["lever", "gait", "seed", *(f"{v:g} m/s: match (named); ran; speed, CoT" for v in speeds), "targets met"])
    for (lever, gait, seed), r in rows.groupby(["lever", "gait", "seed"], sort=False):
        by = {x.vx_cmd: x for x in r.itertuples()}
        out.append(md.row([lever, gait.replace("_", " "), seed, *(_cell(by[v]) if v in by else "-" for v in speeds),
                           met[(lever, gait, seed)]]))
    return out


def _count(checks: pd.Series) -> str:
    """Seeds that meet a target, of those it applies to; n/a where it applies to none."""
    judged = checks.dropna()
    return f"{int(judged.astype(bool).sum())}/{len(judged)}" if len(judged) else "n/a"


def verdict_table(verdicts: pd.DataFrame) -> list[str]:
    out = md.head(["lever", "gait", "seeds", "match", "named", "ran", "speed", "all targets"])
    for (lever, gait), v in verdicts.groupby(["lever", "gait"], sort=False):
        n = len(v)
        out.append(md.row([lever, gait.replace("_", " "), n, *(_count(v[c]) for c in
                                                               ("match", "named", "ran", "speed", "met"))]))
    return out


def regression_table(reg: pd.DataFrame, baseline: str, speed: float) -> list[str]:
    out = md.head(["lever", "gait", "seed", f"match at {speed:g} m/s", f"{baseline}: same seed",
                   f"{baseline}: lowest seed", "kept"])
    for r in reg.itertuples():
        # three places: a miss of a few thousandths must not read as equal matches marked "no"
        same = f"{r.baseline_same_seed:.3f}" if np.isfinite(r.baseline_same_seed) else "-"
        kept = "yes" if r.kept else f"**no** ({r.baseline_low - r.match:.3f} short)"
        out.append(md.row([r.lever, r.gait.replace("_", " "), r.seed, f"{r.match:.3f}", same,
                           f"{r.baseline_low:.3f}", kept]))
    return out
