"""Training curves of a study's rows, every seed: episode length (in seconds, so a 100 Hz policy's
rows compare with 50 Hz ones), velocity error, and the control schedules (the fading prior's beta,
the torque limit) where a row logged them. One colour per row, one line style per seed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from analysis.figures import scalars, suptitle  # noqa: E402
from analysis.sweep import load_sweep  # noqa: E402

SEED_STYLES = ("-", "--", ":", "-.")
# (tag, panel title, y label, in policy steps: drawn in seconds, each job at its own policy rate)
PANELS = (("Train/mean_episode_length", "mean training episode length", "s", True),
          ("Metrics/lin_vel_error", "velocity error (training commands)", "m/s", False),
          ("Control/prior_weight", "PD prior weight beta", "beta", False),
          ("Control/torque_limit", "torque limit", "N m", False))


def curves_figure(root: Path, row_names: list[str], path: Path, title: str) -> Path | None:
    """Draw every seed of the named rows under root (root/<row>/<job>); None if nothing was logged."""
    series = []  # (row index, row, seed, scalars, policy dt)
    for i, name in enumerate(row_names):
        d = root / name
        if not d.is_dir():
            continue
        for job in sorted(load_sweep(d).jobs, key=lambda j: j.seed):
            s = scalars(job.dir)
            if s:
                series.append((i, name, job.seed, s, job.policy_dt))
    if not series:
        return None
    panels = [p for p in PANELS if any(p[0] in s for _, _, _, s, _ in series)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False)
    colours = plt.get_cmap("tab10")
    for ax, (tag, panel_title, ylabel, in_steps) in zip(axes[0], panels):
        for i, name, seed, s, dt in series:
            if tag not in s:
                continue
            k = dt if in_steps else 1.0
            ax.plot(s[tag].index, s[tag].values * k, color=colours(i % 10),
                    ls=SEED_STYLES[seed % len(SEED_STYLES)], lw=1.1, label=f"{name} s{seed}")
        ax.set_title(panel_title, fontsize=10)
        ax.set_xlabel("training iteration")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    suptitle(fig, title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
