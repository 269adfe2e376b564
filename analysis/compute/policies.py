"""One policy for all gaits against one policy per gait, the numbers: per (constraints, gait row,
command) cell, each side's per-seed gait match, the episodes that ran their 10 s, their speed and CoT
and the falls beside them; then the comparison's targets."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from analysis.compute.targets import Targets
from analysis.load.paper import GAITS
from analysis.load.sweep import mode_order

MATCH_SPEED = Targets.match_speed  # m/s: where the gait match is judged (soft constraints)
MATCH_MARGIN = 0.05  # the one policy's match may lie this far below the per-gait row's mean...
STUDENT_MATCH = 0.80  # ...or at least this (a student's own target, not the tables' floor)
SPEED_COMMANDS = tuple(v for v, _ in Targets.speed_tolerances)  # the tables' speed targets: 1 and 2 m/s...
SPEED_TOLERANCE = max(t for _, t in Targets.speed_tolerances)  # ...within 10%


@dataclass(frozen=True)
class CellSummary:
    """One side of one cell."""

    matches: tuple[tuple[int, float], ...]  # (seed, gait match), by seed
    ran: int  # episodes that ran their 10 s
    n: int
    speed: float | None  # mean forward speed over those
    cot: tuple[float, ...]  # CoT of each of those (the episodes' own energy definition)
    falls: tuple[tuple[int, float], ...]  # (seed, abort time), by seed


def cell_summary(cell: pd.DataFrame) -> CellSummary:
    ran = cell[cell["success"].astype(bool)]
    falls = cell[~cell["success"].astype(bool)].sort_values("seed")
    return CellSummary(
        # a seed's match is the mean over its episodes (several per seed and command since the evaluation
        # runs perturbed starts beside the standstill)
        matches=tuple((int(seed), float(m)) for seed, m in cell.groupby("seed")["gait_match"].mean().items()),
        ran=len(ran), n=len(cell), speed=ran["mean_forward_speed"].mean() if len(ran) else None,
        cot=tuple(ran["cot"].dropna().astype(float)), falls=tuple((int(r.seed), r.abort_time_s) for r in falls.itertuples()))


@dataclass(frozen=True)
class ComparisonRow:
    mode: str
    gait: str
    vx: float
    per_gait: CellSummary
    one: CellSummary


def comparison_rows(per_gait: pd.DataFrame, one: pd.DataFrame) -> list[ComparisonRow]:
    rows = []
    for mode in mode_order(set(per_gait["mode"]) | set(one["mode"])):
        for gait in [g for g, _ in GAITS]:
            for vx in sorted(set(per_gait["vx_cmd"]) | set(one["vx_cmd"]), reverse=True):
                sides = [df[(df["mode"] == mode) & (df["gait"] == gait) & (df["vx_cmd"] == vx)] for df in (per_gait, one)]
                if all(s.empty for s in sides):
                    continue
                rows.append(ComparisonRow(mode, gait, vx, *(cell_summary(s) for s in sides)))
    return rows


@dataclass(frozen=True)
class Verdict:
    name: str
    required: str
    measured: str
    met: bool


def targets(per_gait: pd.DataFrame, one: pd.DataFrame, teacher_seed: dict | None = None) -> list[Verdict]:
    """The comparison's targets; with teacher_seed ((gait, seed) -> its teacher's seed) each seed's
    match is held against its own teacher's, else against the per-gait row's mean over its seeds."""
    out = []
    soft1 = lambda df: df[(df["mode"] == "soft") & (df["vx_cmd"] == MATCH_SPEED) & (df["gait"] != "none")]  # noqa: E731
    ref = soft1(per_gait).groupby("gait")["gait_match"].mean()
    ref_seed = soft1(per_gait).groupby(["gait", "seed"])["gait_match"].mean()
    short = []
    # each seed's mean over its episodes, as the teacher's row is a mean: one episode's dip is noise
    by_seed = soft1(one).groupby(["gait", "seed"])["gait_match"].mean()
    for (gait, seed), match in by_seed.items():
        own = (teacher_seed or {}).get((gait, int(seed)))
        base = ref_seed.get((gait, own)) if own is not None else ref.get(gait)
        need = min((STUDENT_MATCH if base is None else base) - MATCH_MARGIN, STUDENT_MATCH)
        if not match >= need:
            short.append(f"{gait} s{int(seed)} {match:.3f} < {need:.3f}")
    whose = "its own teacher's (teachers.json)" if teacher_seed else "the per-gait row's mean"
    out.append(Verdict("gait match at 1 m/s, soft, every seed", f"within {MATCH_MARGIN} of {whose}, or >= {STUDENT_MATCH}",
                       "; ".join(short) or "all rows", not short and not soft1(one).empty))
    for mode in mode_order(set(one["mode"])):
        k_ref = int(per_gait[per_gait["mode"] == mode]["success"].astype(bool).sum())
        n_ref = int((per_gait["mode"] == mode).sum())
        k = int(one[one["mode"] == mode]["success"].astype(bool).sum())
        n = int((one["mode"] == mode).sum())
        # as shares: the two grids may hold different numbers of cells (a partial sweep)
        out.append(Verdict(f"cells run, {mode}", f">= the per-gait grid's {k_ref}/{n_ref}", f"{k}/{n}",
                           n > 0 and n_ref > 0 and k * n_ref >= k_ref * n))
    out.append(cot_within_spread(per_gait, one))
    ran = one[one["success"].astype(bool) & one["vx_cmd"].isin(SPEED_COMMANDS)]
    err = ((ran["mean_forward_speed"] - ran["vx_cmd"]).abs() / ran["vx_cmd"])
    bad = _speed_misses(ran.assign(err=err))
    out.append(Verdict("speed at 1 and 2 m/s (episodes that ran)", f"within {SPEED_TOLERANCE:.0%} of the command",
                       f"worst {err.max():.1%} over {len(ran)} episodes" + ("; " + "; ".join(bad) if bad else "")
                       if len(ran) else "no episode ran", not bad and len(ran) > 0))
    return out


def _speed_misses(ran: pd.DataFrame) -> list[str]:
    """Each (constraints, gait, seed, command) with episodes off the speed target, once, the worst first."""
    out = []
    for (mode, gait, seed, vx), eps in ran.groupby(["mode", "gait", "seed", "vx_cmd"]):
        off = eps[eps["err"] > SPEED_TOLERANCE]
        if len(off):
            worst = off.loc[off["err"].idxmax()]
            out.append((worst.err, f"{mode} {gait} s{int(seed)} at {vx:g} m/s: {len(off)} of {len(eps)} episodes, "
                                   f"the worst {worst.mean_forward_speed:.2f} m/s"))
    return [text for _, text in sorted(out, key=lambda x: -x[0])]


def spread(cell: pd.DataFrame) -> tuple[float, float] | None:
    """The range a per-gait cell's CoT spans: its seeds' mean CoT over the runs that counted, from the lowest
    to the highest; with one seed, the 95% interval over its episodes. None without a CoT."""
    from analysis.compute.stats import mean_interval

    ran = cell[cell["success"].astype(bool) & cell["cot"].notna()]
    if ran.empty:
        return None
    means = ran.groupby("seed")["cot"].mean()
    if len(means) > 1:
        return float(means.min()), float(means.max())
    iv = mean_interval(ran["cot"].astype(float).tolist())
    return (iv.low, iv.high) if iv.low is not None and iv.low == iv.low else (iv.mean, iv.mean)


def cot_within_spread(per_gait: pd.DataFrame, one: pd.DataFrame) -> Verdict:
    """The one policy's mean CoT per cell (over its seeds' counted runs) inside the per-gait cell's spread."""
    outside, n = [], 0
    for (mode, gait, vx), cell in one.groupby(["mode", "gait", "vx_cmd"], sort=True):
        ref = per_gait[(per_gait["mode"] == mode) & (per_gait["gait"] == gait) & (per_gait["vx_cmd"] == vx)]
        band, ran = spread(ref), cell[cell["success"].astype(bool) & cell["cot"].notna()]
        if band is None or ran.empty:
            continue
        n += 1
        mean = float(ran.groupby("seed")["cot"].mean().mean())
        if not band[0] <= mean <= band[1]:
            outside.append(f"{mode} {gait} {vx:g} m/s {mean:.3f} outside [{band[0]:.3f}, {band[1]:.3f}]")
    return Verdict("CoT per cell", "within the per-gait cell's seed spread (one seed: its 95% interval)",
                   "; ".join(outside) or f"all {n} cells", n > 0 and not outside)
