"""Is a grid's measurement trustworthy? Three checks on the evaluated episodes, per setting
(constraints x action space), every seed counted:

1. gait: each gait row performs its gait: the gait match at 1 m/s reaches `match_two_beat` for the
   two-beat gaits (trot, pace) and `match_other` for the others, in every seed, under each constraint
   set of `match_modes` (soft and hard alike for PD targets: an abort-based constraint is no excuse for
   not running the gait);
2. success: at least `soft_success` (soft) / `hard_success` (hard) of the cells (gait row x command x
   seed) run their full duration without an abort;
3. speed: in the cells that ran their full duration at each command of `speed_tolerances`, the mean
   forward speed is within that command's tolerance.

The PD-target grid is judged by `Targets()`, the torque-output grid by TORQUE (every reference row at
0.70 under soft constraints, and 3 m/s within 15%, the targets set for the paper's own action space).

A check on rows or cells that are not in the sweep says so (nothing to judge) rather than passing.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from analysis.load.sweep import Setting, setting_order

MATCH_FLOOR = 0.70  # below this gait match a cell, point or seed is not the gait it is labelled


@dataclass(frozen=True)
class Targets:
    match_two_beat: float = 0.80
    match_other: float = MATCH_FLOOR
    two_beat: tuple[str, ...] = ("trot", "pace")
    match_speed: float = 1.0  # m/s, the command the gait match is judged at
    match_modes: tuple[str, ...] = ("soft", "hard")  # the constraint sets whose gait match is judged
    soft_success: float = 0.80
    hard_success: float = 0.60
    speed_tolerances: tuple[tuple[float, float], ...] = ((1.0, 0.10), (2.0, 0.10))  # (command m/s, tolerance)


TORQUE = Targets(match_two_beat=MATCH_FLOOR, match_modes=("soft",),
                 speed_tolerances=((1.0, 0.10), (2.0, 0.10), (3.0, 0.15)))


def targets_for(setting: Setting) -> Targets:
    """The targets a setting's grid is judged by: TORQUE for torque output, the defaults otherwise."""
    return TORQUE if setting.action.startswith("torque") else Targets()


@dataclass(frozen=True)
class Check:
    setting: Setting
    name: str  # gait | success | speed
    required: str
    measured: str
    passed: bool | None  # None: nothing in the sweep to judge
    shortfall: str  # what missed, and by how much ("" when passed)


def _cells(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (gait, command, seed): all its episodes ran the full duration; mean speed, match."""
    g = df.groupby(["gait", "vx_cmd", "seed"], sort=True)
    return g.agg(ran=("success", "all"), speed=("mean_forward_speed", "mean"),
                 match=("gait_match", "mean")).reset_index()


def _near(value: float, bound: float) -> str:
    """A value beside a bound, with the digits that show which side it is on (0.798 < 0.80, not 0.80)."""
    return f"{value:.3f}" if round(value, 2) == round(bound, 2) or abs(value - bound) < 0.005 else f"{value:.2f}"


def check_setting(df: pd.DataFrame, setting: Setting, t: Targets = Targets()) -> list[Check]:
    """The three checks for one setting's episodes (episodes() rows; success = ran without an abort)."""
    d = df[(df["mode"] == setting.mode) & (df["action"] == setting.action)]
    cells = _cells(d) if len(d) else pd.DataFrame(columns=["gait", "vx_cmd", "seed", "ran", "speed", "match"])
    out = []
    if setting.mode in t.match_modes:
        at = cells[(cells["gait"] != "none") & ((cells["vx_cmd"] - t.match_speed).abs() < 1e-9)]
        misses, parts = [], []
        for gait, rows in at.groupby("gait", sort=True):
            need = t.match_two_beat if gait in t.two_beat else t.match_other
            parts.append(f"{gait} " + ", ".join(f"s{int(r.seed)} {r.match:.2f}" for r in rows.itertuples()))
            misses += [f"{gait} s{int(r.seed)} {_near(r.match, need)} < {need:.2f} (by {_near(need - r.match, 0.005)})"
                       for r in rows.itertuples() if r.match < need]
        floors = (f">= {t.match_two_beat:.2f} (every reference row)" if t.match_two_beat == t.match_other else
                  f">= {t.match_two_beat:.2f} ({', '.join(t.two_beat)}), >= {t.match_other:.2f} (others)")
        out.append(Check(setting, "gait", f"{floors} at {t.match_speed:g} m/s, every seed",
                         "; ".join(parts) or "-", (not misses) if len(at) else None, "; ".join(misses)))
    need = t.soft_success if setting.mode == "soft" else t.hard_success if setting.mode == "hard" else None
    if need is not None:
        k, n = int(cells["ran"].sum()), len(cells)
        share = k / n if n else 0.0
        out.append(Check(setting, "success", f">= {100 * need:.0f}% of cells run their full duration",
                         f"{k}/{n} ({100 * share:.0f}%)" if n else "-", (share >= need) if n else None,
                         "" if not n or share >= need else f"{100 * (need - share):.0f} points short"))
    tolerance = dict(t.speed_tolerances)
    ran = cells[cells["ran"] & cells["vx_cmd"].isin(list(tolerance))]
    err = (ran["speed"] - ran["vx_cmd"]).abs() / ran["vx_cmd"]
    off = ran[err > ran["vx_cmd"].map(tolerance)]
    by_tolerance: dict[float, list[str]] = {}
    for v, tol in t.speed_tolerances:
        by_tolerance.setdefault(tol, []).append(f"{v:g}")
    groups = [f"{100 * tol:.0f}%" + (" of the command" if not k else "") + f" at {', '.join(vs)} m/s"
              for k, (tol, vs) in enumerate(by_tolerance.items())]
    out.append(Check(setting, "speed", f"within {' and '.join(groups)} (cells that ran)",
                     f"worst {100 * err.max():.1f}% over {len(ran)} cells" if len(ran) else "-",
                     off.empty if len(ran) else None,
                     "; ".join(f"{r.gait} s{int(r.seed)} at {r.vx_cmd:g}: {r.speed:.2f} m/s" for r in off.itertuples())))
    return out


def check_all(df: pd.DataFrame, t: Targets | None = None) -> list[Check]:
    """Every setting's checks, by `t` or, without it, by each setting's own targets (targets_for)."""
    settings = setting_order({Setting(m, a) for m, a in zip(df["mode"], df["action"])})
    return [c for s in settings for c in check_setting(df, s, t or targets_for(s))]
