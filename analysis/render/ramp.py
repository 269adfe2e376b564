"""The speed ramp's figure (studies.cheapest_ramp): speed, gait commanded and named, and CoT along it."""

from __future__ import annotations

import numpy as np

from analysis.render.figures import gait_colour

# the cheapest-gait run in a colour no gait has (the gaits take tab10's), the command beside it in grey
CHEAPEST, COMMAND = "#000000", "#9a9a9a"


def _mean(values: list) -> float:
    defined = [v for v in values if v is not None]
    return float(np.mean(defined)) if defined else np.nan


def figure(results: dict, path) -> None:
    """Three panels over time: the command and each run's mean speed; for the cheapest-gait run the gait
    commanded (shaded) and, per window, the gait its standstill episode's footfalls name; each run's CoT
    per window (episode mean). `results`: run name -> ScheduleResult, "cheapest" among them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_g, ax_c) = plt.subplots(3, 1, figsize=(10, 8), sharex=True, constrained_layout=True)
    cheap = results["cheapest"]
    t = [(w.start_s + w.end_s) / 2 for w in cheap.windows]
    ax_v.plot(t, [w.command for w in cheap.windows], color=COMMAND, lw=1, ls=":", label="command")
    for run, r in results.items():
        style = {"lw": 2.0, "color": CHEAPEST} if run == "cheapest" else {"lw": 1.0, "ls": "--", "color": gait_colour(run)}
        ts = [(w.start_s + w.end_s) / 2 for w in r.windows]
        ax_v.plot(ts, [_mean(w.speed) for w in r.windows], label=f"{run} (speed)", **style)
        ax_c.plot(ts, [_mean(w.cot) for w in r.windows], label=run, **style)
    gaits = sorted({e.split(":")[1] for e in cheap.schedule.split(", ")} | {n for w in cheap.windows for n in w.named if n})
    for seg in cheap.segments:
        ax_g.axvspan(seg.start_s, seg.end_s, color=gait_colour(seg.gait), alpha=0.15, lw=0)
        ax_g.text((seg.start_s + seg.end_s) / 2, len(gaits) - 0.4, seg.gait, ha="center", va="top", fontsize=8)
    named = [(m, w.named[0]) for m, w in zip(t, cheap.windows) if w.named and w.named[0]]
    ax_g.scatter([m for m, _ in named], [gaits.index(n) for _, n in named], c=[gait_colour(n) for _, n in named],
                 s=30, zorder=3)
    ax_g.set_yticks(range(len(gaits)), gaits)
    ax_g.set_ylim(-0.5, len(gaits) - 0.3)
    ax_g.set_ylabel("gait (shaded: commanded;\ndots: named, standstill episode)")
    ax_v.set_ylabel("forward speed (m/s)")
    ax_c.set_ylabel(f"CoT ({cheap.cot_energy}) per window")
    ax_c.set_xlabel("time (s)")
    for ax in (ax_v, ax_c):
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
        ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)
