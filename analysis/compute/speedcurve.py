"""CoT against speed for every gait, from a speed sweep (eval=speed_sweep): where each gait is cheapest,
which gait is cheapest at each speed, and the speeds where that changes (Hoyt and Taylor's question,
Nature 1981, asked of the robot).

- `curves(df)`: per setting, gait and commanded speed, CoT over the successful episodes (all seeds
  pooled: mean, standard deviation, standard error), success fraction, achieved speed and gait match; a
  point whose gait match is below LOW_MATCH is marked: it is not that gait;
- `minima(curve)`: each gait's minimum-CoT speed, with the speeds whose CoT is within one standard
  error of the minimum as its uncertainty; a minimum only where valid points lie on both sides of it
  (else the edge it sits on), and every gait listed, "no valid point" where so. A valid point has a
  defined CoT, a gait match of at least LOW_MATCH and an achieved speed within SPEED_TOLERANCE of
  its command;
- `crossings(v, d, se)`: where a difference curve d(v) = CoT_a - CoT_b changes sign beyond its noise
  (points within z standard errors of 0 decide nothing), interpolated, with the bracketing interval;
- `cheapest(curve)`: the cheapest gait at each speed (ties within one standard error said so) and the
  crossovers between the gaits that take turns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.compute.targets import MATCH_FLOOR, Targets
from gait_sweep.mdp.energy import GRAVITY as G

LOW_MATCH = MATCH_FLOOR  # below this gait match a point is not the gait it is labelled
# a point counts only where its achieved speed is this close to the command (0.25 m/s commands run
# 0.31-0.38 m/s: their CoT is not the CoT at 0.25 m/s)
SPEED_TOLERANCE = dict(Targets.speed_tolerances)[1.0]  # the targets' tolerance at 1 m/s
KEYS = ["mode", "action", "gait"]
CURVE_COLUMNS = KEYS + ["vx_cmd", "episodes", "seeds", "success", "n_cot", "cot_mean", "cot_sd", "cot_se", "speed_mean",
                        "speed_sd", "gait_match", "low_match", "off_speed"]
# edge: "" for a minimum with valid points on both sides; "lowest" / "highest": the cheapest valid point
# is the slowest / fastest one, so the curve may go on falling beyond it; "none": no valid point
MINIMA_COLUMNS = KEYS + ["min_cot_speed", "min_cot", "min_cot_se", "speed_lo", "speed_hi", "speeds", "edge"]
BEST_COLUMNS = ["mode", "action", "vx_cmd", "cheapest", "cot", "next", "margin", "tie"]


def curves(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (mode, action, gait, vx_cmd) of an episodes table (analysis.load.results.episodes)."""
    rows = []
    for (mode, action, gait, vx), g in df.groupby(KEYS + ["vx_cmd"], sort=True):
        ok = g[g["success"] & g["cot"].notna()]
        cot = ok["cot"].to_numpy(float)
        match = g["gait_match"].mean() if gait != "none" else np.nan
        rows.append({
            "mode": mode, "action": action, "gait": gait, "vx_cmd": float(vx), "episodes": len(g),
            "seeds": g["seed"].nunique(), "success": float(g["success"].mean()), "n_cot": len(cot),
            "cot_mean": float(cot.mean()) if len(cot) else np.nan,
            "cot_sd": float(cot.std(ddof=1)) if len(cot) > 1 else np.nan,
            "cot_se": float(cot.std(ddof=1) / np.sqrt(len(cot))) if len(cot) > 1 else np.nan,
            "speed_mean": float(ok["mean_forward_speed"].mean()) if len(ok) else np.nan,
            "speed_sd": float(ok["mean_forward_speed"].std(ddof=1)) if len(ok) > 1 else np.nan,
            "gait_match": float(match), "low_match": bool(gait != "none" and match < LOW_MATCH),
            "off_speed": bool(len(ok) == 0 or abs(ok["mean_forward_speed"].mean() - vx) > SPEED_TOLERANCE * abs(vx)),
        })
    return pd.DataFrame(rows, columns=CURVE_COLUMNS)


def usable(curve: pd.DataFrame) -> pd.DataFrame:
    """The points that count: a defined CoT, the gait it is labelled (not a low match), and the speed
    it was commanded (achieved within SPEED_TOLERANCE)."""
    off = curve["off_speed"] if "off_speed" in curve else False
    return curve[curve["cot_mean"].notna() & ~curve["low_match"] & ~off]


def minima(curve: pd.DataFrame) -> pd.DataFrame:
    """Each gait's cheapest valid point; a minimum only where valid points lie on both sides of it, else
    the edge it sits on. Every gait of the curve gets a row, "none" where it has no valid point."""
    rows = []
    for key, points in curve.groupby(KEYS, sort=True):
        g = usable(points).sort_values("vx_cmd")
        if g.empty:
            rows.append({**dict(zip(KEYS, key)), "min_cot_speed": np.nan, "min_cot": np.nan, "min_cot_se": np.nan,
                         "speed_lo": np.nan, "speed_hi": np.nan, "speeds": 0, "edge": "none"})
            continue
        best = g.loc[g["cot_mean"].idxmin()]
        se = 0.0 if np.isnan(best["cot_se"]) else float(best["cot_se"])
        near = g[g["cot_mean"] <= best["cot_mean"] + se]
        v = float(best["vx_cmd"])
        edge = "lowest" if v == g["vx_cmd"].min() else "highest" if v == g["vx_cmd"].max() else ""
        rows.append({**dict(zip(KEYS, key)), "min_cot_speed": v, "min_cot": float(best["cot_mean"]),
                     "min_cot_se": best["cot_se"], "speed_lo": float(near["vx_cmd"].min()),
                     "speed_hi": float(near["vx_cmd"].max()), "speeds": len(g), "edge": edge})
    return pd.DataFrame(rows, columns=MINIMA_COLUMNS)


@dataclass(frozen=True)
class Crossing:
    speed: float  # where the interpolated difference is zero
    lo: float  # the decided points that bracket it: the crossing lies in [lo, hi]
    hi: float
    sign_before: int  # +1: a was dearer below the crossing, -1: a was cheaper


def crossings(v: np.ndarray, d: np.ndarray, se: np.ndarray | None = None, z: float = 1.0) -> list[Crossing]:
    """Sign changes of d(v) beyond noise. A point decides a sign only when |d| > z * se (se NaN or
    None: no noise known, any non-zero d decides); between two decided points of opposite sign the
    crossing is the first zero of d's linear interpolation over the points between them."""
    v, d = np.asarray(v, float), np.asarray(d, float)
    se = np.zeros_like(d) if se is None else np.nan_to_num(np.asarray(se, float), nan=0.0)
    keep = ~np.isnan(d)
    v, d, se = v[keep], d[keep], se[keep]
    order = np.argsort(v)
    v, d, se = v[order], d[order], se[order]
    sign = np.where(d > z * se, 1, np.where(d < -z * se, -1, 0))
    decided = np.flatnonzero(sign != 0)
    out = []
    for i, j in zip(decided[:-1], decided[1:]):
        if sign[i] == sign[j]:
            continue
        for k in range(i, j):  # the first zero of the piecewise-linear d between them
            if d[k] == 0.0:
                at = v[k]
                break
            if np.sign(d[k]) != np.sign(d[k + 1]):
                at = v[k] + (v[k + 1] - v[k]) * d[k] / (d[k] - d[k + 1])
                break
        else:
            at = v[j]
        out.append(Crossing(speed=float(at), lo=float(v[i]), hi=float(v[j]), sign_before=int(sign[i])))
    return out


def cheapest(curve: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(per setting and speed: the cheapest gait and its margin over the next, "tie" when the margin is
    within their combined standard error; the crossovers between gaits cheapest at neighbouring speeds)."""
    pts = usable(curve)
    best_rows, cross_rows = [], []
    for (mode, action), s in pts.groupby(["mode", "action"], sort=True):
        winners = []
        for vx, g in s.groupby("vx_cmd", sort=True):
            g = g.sort_values("cot_mean")
            first = g.iloc[0]
            row = {"mode": mode, "action": action, "vx_cmd": float(vx), "cheapest": first["gait"],
                   "cot": float(first["cot_mean"]), "next": "", "margin": np.nan, "tie": False}
            if len(g) > 1:
                second = g.iloc[1]
                margin = float(second["cot_mean"] - first["cot_mean"])
                noise = float(np.nansum([first["cot_se"] ** 2, second["cot_se"] ** 2]) ** 0.5)
                row.update(next=second["gait"], margin=margin, tie=bool(margin <= noise))
            best_rows.append(row)
            winners.append(row["cheapest"])
        pairs = {tuple(sorted((a, b))) for a, b in zip(winners[:-1], winners[1:]) if a != b}
        for a, b in sorted(pairs):
            ga = s[s["gait"] == a].set_index("vx_cmd")
            gb = s[s["gait"] == b].set_index("vx_cmd")
            common = ga.index.intersection(gb.index)
            d = (ga.loc[common, "cot_mean"] - gb.loc[common, "cot_mean"]).to_numpy()
            se = np.hypot(np.nan_to_num(ga.loc[common, "cot_se"].to_numpy()), np.nan_to_num(gb.loc[common, "cot_se"].to_numpy()))
            for c in crossings(common.to_numpy(), d, se):
                below, above = (b, a) if c.sign_before > 0 else (a, b)
                cross_rows.append({"mode": mode, "action": action, "cheaper_below": below, "cheaper_above": above,
                                   "speed": c.speed, "speed_lo": c.lo, "speed_hi": c.hi})
    cols = ["mode", "action", "cheaper_below", "cheaper_above", "speed", "speed_lo", "speed_hi"]
    return pd.DataFrame(best_rows, columns=BEST_COLUMNS), pd.DataFrame(cross_rows, columns=cols)


def froude(speed, hip_height_m: float):
    """v^2 / (g h): the dimensionless speed of Alexander and Jayes (1983); quadrupeds change gait at
    similar Froude numbers whatever their size (walk to trot near 0.5)."""
    return np.asarray(speed, float) ** 2 / (G * hip_height_m)
