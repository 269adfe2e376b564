"""A cell's statistics: the confidence interval of its mean CoT, and how many seeds it would take to
tell two cells apart.

The interval treats a cell's episodes (seeds x episodes per seed) as one sample: Student's t over all
of them. Episodes of one seed share a policy, so where the seeds differ more than the episodes of a
seed, the seed count is what limits it; `seeds_to_separate` uses the spread of the seeds' means for
that reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

from analysis.load.paper import GAITS

LEVEL = 0.95  # every interval the reports print
ALPHA, POWER = 0.05, 0.8  # a two-sided test at 5% that finds a true difference 80% of the time
MAX_SEEDS = 1000  # beyond it, "more than 1000"


@dataclass(frozen=True)
class Interval:
    mean: float | None
    low: float | None
    high: float | None
    n: int

    @property
    def half_width(self) -> float | None:
        return None if self.low is None else (self.high - self.low) / 2


def mean_interval(values, level: float = LEVEL) -> Interval:
    """The mean and its two-sided Student-t interval; one value has a mean but no interval, none neither."""
    x = np.asarray(pd.Series(values, dtype=float).dropna())
    n = len(x)
    if n == 0:
        return Interval(None, None, None, 0)
    mean = float(x.mean())
    if n == 1:
        return Interval(mean, None, None, 1)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1) * x.std(ddof=1) / math.sqrt(n))
    return Interval(mean, mean - half, mean + half, n)


def seeds_to_separate(delta: float, sd: float, alpha: float = ALPHA, power: float = POWER) -> int | None:
    """The fewest seeds per cell for a two-sample t-test (equal spread `sd` of the seeds' means, equal
    counts) to find a difference `delta` with the given power; None if no difference or no spread is
    known, MAX_SEEDS + 1 if it takes more than MAX_SEEDS."""
    if not (np.isfinite(delta) and np.isfinite(sd)) or delta == 0:
        return None
    if sd == 0:
        return 2
    for n in range(2, MAX_SEEDS + 1):
        df = 2 * n - 2
        ncp = abs(delta) / (sd * math.sqrt(2 / n))
        crit = stats.t.ppf(1 - alpha / 2, df)
        if stats.nct.sf(crit, df, ncp) + stats.nct.cdf(-crit, df, ncp) >= power:
            return n
    return MAX_SEEDS + 1


def seed_means(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per (mode, action, gait, command, seed): the mean CoT of the successful episodes."""
    ok = episodes[episodes["success"].astype(bool) & episodes["cot"].notna()]
    keys = ["mode", "action", "gait", "command", "seed"]
    return ok.groupby(keys, sort=False)["cot"].mean().reset_index()


def separation_table(episodes: pd.DataFrame) -> pd.DataFrame:
    """For every pair of gait rows of one setting at one command: their CoT difference, the pooled spread
    of their seeds' means and the seeds per row a test would need to tell them apart (ALPHA, POWER)."""
    means = seed_means(episodes)
    rows = []
    for (mode, action, command), sel in means.groupby(["mode", "action", "command"], sort=False):
        by_gait = {g: s["cot"].to_numpy() for g, s in sel.groupby("gait", sort=False)}
        gaits = [g for g, _ in GAITS if g in by_gait] + sorted(set(by_gait) - {g for g, _ in GAITS})
        for i, a in enumerate(gaits):
            for b in gaits[i + 1:]:
                xa, xb = by_gait[a], by_gait[b]
                sd = _pooled_sd(xa, xb)
                delta = float(xa.mean() - xb.mean())
                rows.append({"mode": mode, "action": action, "command": command, "gait_a": a, "gait_b": b,
                             "seeds_a": len(xa), "seeds_b": len(xb), "cot_diff": delta, "pooled_sd": sd,
                             "seeds_needed": seeds_to_separate(delta, sd) if sd is not None else None})
    return pd.DataFrame(rows, columns=["mode", "action", "command", "gait_a", "gait_b", "seeds_a", "seeds_b", "cot_diff",
                                       "pooled_sd", "seeds_needed"])


def _pooled_sd(xa: np.ndarray, xb: np.ndarray) -> float | None:
    dof = len(xa) + len(xb) - 2
    if len(xa) < 2 or len(xb) < 2:
        return None
    return float(math.sqrt(((len(xa) - 1) * xa.var(ddof=1) + (len(xb) - 1) * xb.var(ddof=1)) / dof))
