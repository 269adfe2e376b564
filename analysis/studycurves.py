"""Training curves of a study's rows, every seed: episode length (in seconds, so a 100 Hz policy's
rows compare with 50 Hz ones), velocity error, and the control schedules (the fading prior's beta,
the torque limit) where a row logged them. One colour per row, one line style per seed.

    python -m analysis.studycurves runs/torque_cv2 runs/torque_v2 --out curves.png   # any sweeps
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from analysis.load.sweep import load_sweep  # noqa: E402
from analysis.load.trainlog import scalars  # noqa: E402
from analysis.render.figures import save_figure, suptitle  # noqa: E402

SEED_STYLES = ("-", "--", ":", "-.")
# (tag, panel title, y label, in policy steps: drawn in seconds, each job at its own policy rate)
PANELS = (("Train/mean_episode_length", "mean training episode length", "s", True),
          ("Metrics/lin_vel_error", "velocity error (training commands)", "m/s", False),
          ("Control/prior_weight", "PD prior weight beta", "beta", False),
          ("Control/torque_limit", "torque limit", "N m", False))


def curves_figure(sweeps: list[Path], path: Path, title: str) -> Path | None:
    """Draw every job of the given sweep directories (a study row, or any `-m` sweep): one colour per
    sweep, and per gait where a sweep holds several; None if nothing was logged."""
    series = []  # (group index, label, seed, scalars, policy dt)
    groups: dict[tuple[Path, str], int] = {}  # (sweep, label) -> colour index
    for d in sweeps:
        if not d.is_dir():
            continue
        jobs = sorted(load_sweep(d).jobs, key=lambda j: (j.gait, j.seed))
        several_gaits = len({j.gait for j in jobs}) > 1
        for job in jobs:
            s = scalars(job.dir)
            if s:
                label = f"{d.name} {job.gait}" if several_gaits else d.name
                i = groups.setdefault((d, label), len(groups))
                series.append((i, label, job.seed, s, job.policy_dt))
    if not series:
        return None
    panels = [p for p in PANELS if any(p[0] in s for _, _, _, s, _ in series)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False)
    colours = plt.get_cmap("tab10")
    for ax, (tag, panel_title, ylabel, in_steps) in zip(axes[0], panels):
        for i, label, seed, s, dt in series:
            if tag not in s:
                continue
            k = dt if in_steps else 1.0
            ax.plot(s[tag].index, s[tag].values * k, color=colours(i % 10),
                    ls=SEED_STYLES[seed % len(SEED_STYLES)], lw=1.1, label=f"{label} s{seed}")
        ax.set_title(panel_title, fontsize=10)
        ax.set_xlabel("training iteration")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    suptitle(fig, title)
    save_figure(fig, path, dpi=100, tight=False)
    return path


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.studycurves",
                                 description="training curves of sweep directories, every job")
    ap.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (hydra.sweep.dir of a -m run)")
    ap.add_argument("--out", type=Path, required=True, help="the PNG to write")
    ap.add_argument("--title", default="training curves, every seed")
    args = ap.parse_args(argv)
    missing = [str(d) for d in args.sweeps if not d.is_dir()]
    if missing:
        ap.error(f"not a directory: {', '.join(missing)}")
    drawn = curves_figure(args.sweeps, args.out, args.title)
    if drawn is None:
        ap.error("no training curves logged under " + ", ".join(map(str, args.sweeps)))
    print(drawn)


if __name__ == "__main__":
    main()
