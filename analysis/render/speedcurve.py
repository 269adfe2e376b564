"""The speed sweep's curves (analysis.compute.speedcurve) rendered: CoT against commanded and achieved
speed per setting (a figure), and the tables of minimum-CoT speeds, crossovers and the cheapest gait at
each speed (Markdown).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.compute.speedcurve import LOW_MATCH, SPEED_TOLERANCE, cheapest, froude, minima
from analysis.render import markdown as md
from gait_sweep.mdp.energy import GRAVITY as G


def figure(curve: pd.DataFrame, cross: pd.DataFrame, path, energy: str, labels: dict[str, str],
           hip_height_m: float | None = None):
    """Per setting, CoT against commanded speed (left) and achieved speed (right), mean and standard
    deviation over the successful episodes of all seeds; hollow: a point that does not count (usable());
    a star at each gait's minimum between valid points; dashed lines at the crossovers. Returns the path or None."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.render.figures import gait_colour, legend_outside, save_figure, suptitle

    settings = sorted({(m, a) for m, a in zip(curve["mode"], curve["action"])})
    if curve.empty or curve["cot_mean"].notna().sum() == 0:
        return None
    fig, axes = plt.subplots(len(settings), 2, figsize=(12, 4.2 * len(settings)), squeeze=False, sharey="row")
    mins = minima(curve)
    for row, (mode, action) in zip(axes, settings):
        s = curve[(curve["mode"] == mode) & (curve["action"] == action)]
        for gait, g in s.groupby("gait", sort=True):
            g = g.sort_values("vx_cmd")
            for ax, x, xerr in ((row[0], g["vx_cmd"], None), (row[1], g["speed_mean"], g["speed_sd"])):
                colour = gait_colour(gait)
                ax.errorbar(x, g["cot_mean"], yerr=g["cot_sd"], xerr=xerr, lw=1.2, capsize=2,
                            label=labels.get(gait, gait), color=colour)
                low = (g["low_match"] | g["off_speed"]).to_numpy()  # the points that do not count
                ax.scatter(x[~low], g["cot_mean"][~low], color=colour, s=25, zorder=3)
                ax.scatter(x[low], g["cot_mean"][low], facecolors="white", edgecolors=colour, s=40, zorder=3)
            m = mins[(mins["mode"] == mode) & (mins["action"] == action) & (mins["gait"] == gait)]
            m = m[m["edge"] == ""]  # a star only at a minimum with valid points on both sides
            if not m.empty:
                row[0].scatter(m["min_cot_speed"], m["min_cot"], marker="*", s=160, color=colour, edgecolors="k", zorder=4)
        c = cross[(cross["mode"] == mode) & (cross["action"] == action)] if not cross.empty else cross
        for r in c.itertuples():
            row[0].axvline(r.speed, color="0.4", ls="--", lw=1)
            row[0].axvspan(r.speed_lo, r.speed_hi, color="0.85", alpha=0.4, lw=0)
        for ax, xl in ((row[0], "commanded forward speed (m/s)"), (row[1], "achieved forward speed (m/s)")):
            ax.set_xlabel(xl)
            ax.grid(alpha=0.3)
            ax.set_title(f"{mode} constraints, {action} actions", fontsize=10)
        row[0].set_ylabel(f"CoT ({energy} energy)")
        if hip_height_m:
            top = row[0].secondary_xaxis("top", functions=(lambda v: froude(np.abs(v), hip_height_m),
                                                            lambda f: np.sqrt(np.abs(f) * G * hip_height_m)))
            top.set_xlabel(f"Froude number v^2/(g h), h = {hip_height_m:.2f} m (hip height)", fontsize=8)
    suptitle(fig, "CoT against speed, all seeds (mean and sd of successful episodes; hollow: not counted, gait "
                  f"match below {LOW_MATCH:g} or achieved speed off the command by more than "
                  f"{100 * SPEED_TOLERANCE:.0f}%; star: a minimum between valid points; dashed: crossover, grey: its interval)")
    fig.tight_layout()
    legend_outside(fig, axes, "gait")
    save_figure(fig, path, dpi=100)
    return path


def markdown(curve_by_energy: dict[str, pd.DataFrame], labels: dict[str, str],
             hip_height_m: float | None = None) -> list[str]:
    """The tables of minimum-CoT speeds and crossovers under each energy definition (with Froude numbers
    when the hip height is known), and the cheapest gait at each speed under the first."""
    # the Froude column, when the hip height is known: its header, a speed's value, an empty cell
    fr_head, fr_blank = (["Froude"], ["-"]) if hip_height_m else ([], [])
    fr = (lambda v: [f"{float(froude(v, hip_height_m)):.2f}"]) if hip_height_m else (lambda v: [])
    out = md.head(["energy", "setting", "gait", "minimum-CoT speed (m/s)", "within 1 SE", "CoT there", *fr_head,
                   "valid points"])
    cross_lines = md.head(["energy", "setting", "cheaper below", "cheaper above", "crossover (m/s)", "interval",
                           *fr_head])
    edge_text = {"lowest": "at the slowest valid point: may fall further below it",
                 "highest": "at the fastest valid point: still falling"}
    for energy, curve in curve_by_energy.items():
        for r in minima(curve).itertuples():
            name, where = labels.get(r.gait, r.gait), f"{r.mode}, {r.action}"
            if r.edge == "none":
                out.append(md.row([energy, where, name, "no valid point", "-", "-", *fr_blank, 0]))
                continue
            speed = f"{r.min_cot_speed:g}" + (f" ({edge_text[r.edge]})" if r.edge else "")
            out.append(md.row([energy, where, name, speed, f"{r.speed_lo:g}-{r.speed_hi:g}", f"{r.min_cot:.3f}",
                               *fr(r.min_cot_speed), r.speeds]))
        crossed = cheapest(curve)[1]
        for r in crossed.itertuples():
            cross_lines.append(md.row([energy, f"{r.mode}, {r.action}", labels.get(r.cheaper_below, r.cheaper_below),
                                       labels.get(r.cheaper_above, r.cheaper_above), f"{r.speed:.2f}",
                                       f"{r.speed_lo:g}-{r.speed_hi:g}", *fr(r.speed)]))
        for mode, action in sorted(set(zip(curve["mode"], curve["action"])) - set(zip(crossed["mode"], crossed["action"]))):
            cross_lines.append(md.row([energy, f"{mode}, {action}", "-", "-", "none (one gait cheapest at every valid "
                                       "speed, or the curves within noise)", "-", *fr_blank]))
    first = next(iter(curve_by_energy))
    best = cheapest(curve_by_energy[first])[0]
    speeds = md.head(["setting", "speed (m/s)", "cheapest", "CoT", "next", "margin"])
    for r in best.itertuples():
        nxt = labels.get(r.next, r.next) if r.next else "-"
        margin = f"{r.margin:.3f}{' (tie)' if r.tie else ''}" if r.next else "-"
        speeds.append(md.row([f"{r.mode}, {r.action}", f"{r.vx_cmd:g}", labels.get(r.cheapest, r.cheapest),
                              f"{r.cot:.3f}", nxt, margin]))
    return (["### Minimum-CoT speed per gait", "", *out, "", "### Crossovers", "", *cross_lines, "",
             f"### Cheapest gait at each speed ({first} energy)", "", *speeds, ""])
