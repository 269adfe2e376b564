"""Training curves of a study's rows, every seed: episode length (in seconds, so a 100 Hz policy's
rows compare with 50 Hz ones), velocity error, and the control schedules (the fading prior's beta,
the torque limit) where a row logged them. One colour per row, one line style per seed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from analysis.load.trainlog import Curves  # noqa: E402
from analysis.render.figures import save_figure, suptitle  # noqa: E402

SEED_STYLES = ("-", "--", ":", "-.")
# (tag, panel title, y label, in policy steps: drawn in seconds, each job at its own policy rate)
PANELS = (("Train/mean_episode_length", "mean training episode length", "s", True),
          ("Metrics/lin_vel_error", "velocity error (training commands)", "m/s", False),
          ("Control/prior_weight", "PD prior weight beta", "beta", False),
          ("Control/torque_limit", "torque limit", "N m", False))


def curves_figure(series: list[Curves], path: Path, title: str) -> Path | None:
    """One panel per tag any job logged; None if there is nothing to draw."""
    if not series:
        return None
    panels = [p for p in PANELS if any(p[0] in c.scalars for c in series)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2), squeeze=False)
    colours = plt.get_cmap("tab10")
    for ax, (tag, panel_title, ylabel, in_steps) in zip(axes[0], panels):
        for c in series:
            if tag not in c.scalars:
                continue
            k = c.policy_dt if in_steps else 1.0
            ax.plot(c.scalars[tag].index, c.scalars[tag].values * k, color=colours(c.group % 10),
                    ls=SEED_STYLES[c.seed % len(SEED_STYLES)], lw=1.1, label=f"{c.label} s{c.seed}")
        ax.set_title(panel_title, fontsize=10)
        ax.set_xlabel("training iteration")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    suptitle(fig, title)
    save_figure(fig, path, dpi=100, tight=False)
    return path
