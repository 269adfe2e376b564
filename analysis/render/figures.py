"""Figures 2-4 of the paper and two more, from logged runs only (matplotlib, Agg backend).

- Figure 2 (`gait_diagram`): per gait, the stance phases of LH, RH, LF, RF over time, the reference
  (the tracker's desired set, yellow) above the learned contacts (orange), touchdowns of the first
  learned stride numbered in footfall order; from eval.mcap at one command.
- Figures 3 and 4 (`training_curves`): per constraint mode and action space, log learning rate, log mean action-noise
  std, surrogate loss and value-function loss against iteration, one line per gait; every scalar in
  the event files is read (no reservoir down-sampling).
- CoT against commanded speed per gait, mode and action space; mean training reward likewise.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.load.paper import GAIT_LABELS, GAITS
from analysis.load.sweep import Job, Setting, Sweep, setting_order
from analysis.load.trainlog import resume_points, scalars  # noqa: E402
from gait_sweep.config import DIAGRAM_LEGS, LEGS  # noqa: E402
from gait_sweep.logs.mcap_log import episode_at  # noqa: E402

LEG_ROWS = list(DIAGRAM_LEGS)  # the paper's row order (top to bottom), as every diagram
LEG_INDEX = {leg: k for k, leg in enumerate(LEGS)}  # column in logged contact arrays
TRAINING_PANELS = [("Loss/learning_rate", "learning rate", True), ("Policy/mean_std", "mean action-noise std", True),
                   ("Loss/surrogate", "surrogate loss", False), ("Loss/value", "value-function loss", False)]
REFERENCE, LEARNED = "#f2c300", "#f07f1a"  # the paper's yellow and orange
SEED_STYLES = ["-", "--", ":", "-."]  # seed k draws with SEED_STYLES[k % 4]


def gait_colour(gait: str) -> str:
    """One colour per gait in every figure: the table rows take tab10's first colours in order; any other
    gait (a user's, a gait set) one of the remaining ones, fixed by its name."""
    import zlib

    rows = [g for g, _ in GAITS]
    k = rows.index(gait) if gait in rows else len(rows) + zlib.crc32(gait.encode()) % (10 - len(rows))
    return matplotlib.colors.to_hex(plt.get_cmap("tab10")(k % 10))


def seed_style(seed: int) -> str:
    return SEED_STYLES[int(seed) % len(SEED_STYLES)]


def legend_outside(fig, axes, title: str | None = None) -> None:
    """One legend for the figure, right of the panels, so that no line is hidden under it."""
    handles = {}  # label -> its first line
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8,
                   frameon=False, title=title)


def gait_order(jobs: list[Job]) -> list[Job]:
    rank = {g: i for i, (g, _) in enumerate(GAITS)}
    return sorted(jobs, key=lambda j: (rank.get(j.gait, 99), j.gait, j.seed))


def _label(job: Job, jobs: list[Job]) -> str:
    label = GAIT_LABELS.get(job.gait, job.gait)
    if sum(1 for j in jobs if j.gait == job.gait) > 1:
        label += f" (seed {job.seed})"
    return label


def save_figure(fig, path: Path, dpi: int = 110, tight: bool = True) -> None:
    """Every figure's way out: to PNG at `dpi`, cropped to what was drawn (an outside legend included) or,
    with tight=False, laid out by tight_layout at the figure's size; then closed."""
    if tight:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    else:
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
    plt.close(fig)


def suptitle(fig, text: str, fontsize: float = 12.0) -> None:
    """A figure title wrapped to the figure's width: a one-panel figure is narrower than a long title,
    which matplotlib would centre and cut off at both edges."""
    import textwrap

    chars = int(fig.get_figwidth() * 72 / (0.6 * fontsize))  # an average glyph is ~0.6 em wide
    fig.suptitle("\n".join(textwrap.wrap(text, max(20, chars))), fontsize=fontsize)


def training_curves(sweep: Sweep, setting: Setting, path: Path) -> Path | None:
    jobs = gait_order([j for j in sweep.jobs if j.setting == setting])
    data = [(j, scalars(j.dir)) for j in jobs]
    data = [(j, s) for j, s in data if s]
    if not data:
        return None
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    resumed = {j.name: resume_points(j.dir) for j, _ in data}
    for ax, (tag, title, log) in zip(axes.flat, TRAINING_PANELS):
        for job, s in data:
            if tag in s:
                ax.plot(s[tag].index, s[tag].values, label=_label(job, jobs), lw=1.2, color=gait_colour(job.gait),
                        ls=seed_style(job.seed))
                _mark_resumes(ax, s[tag], resumed[job.name], gait_colour(job.gait))
        if log:
            ax.set_yscale("log")
        ax.set_title(("log " if log else "") + title)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("training iteration")
    axes[0, 0].set_ylabel("learning rate (log scale)")
    axes[0, 1].set_ylabel("std (log scale)")
    axes[1, 0].set_ylabel("loss")
    axes[1, 1].set_ylabel("loss")
    mode = setting.mode
    suptitle(fig, f"PPO training, {setting.caption} "
                  f"({'Figure 3' if mode == 'soft' else 'Figure 4' if mode == 'hard' else 'cf. Figures 3-4'})"
                  + ("; x: resumed from a checkpoint" if any(resumed.values()) else ""))
    fig.tight_layout()
    legend_outside(fig, axes, "gait (line style: seed)")
    save_figure(fig, path)
    return path


def _mark_resumes(ax, series: pd.Series, at: list[int], colour: str) -> None:
    """An x on a curve where its training was resumed (resume_points)."""
    hits = [i for i in at if i in series.index]
    if hits:
        ax.scatter(hits, series.loc[hits].values, marker="x", s=30, color=colour, zorder=4)


def training_reward(sweep: Sweep, path: Path) -> Path | None:
    settings = setting_order({j.setting for j in sweep.jobs})
    if not settings:
        return None
    fig, axes = plt.subplots(1, len(settings), figsize=(5.5 * len(settings), 4), squeeze=False)
    drew = False
    for ax, setting in zip(axes[0], settings):
        jobs = gait_order([j for j in sweep.jobs if j.setting == setting])
        for job in jobs:
            s = scalars(job.dir).get("Train/mean_reward")
            if s is not None:
                ax.plot(s.index, s.values, label=_label(job, jobs), lw=1.2, color=gait_colour(job.gait),
                        ls=seed_style(job.seed))
                _mark_resumes(ax, s, resume_points(job.dir), gait_colour(job.gait))
                drew = True
        ax.set_title(setting.caption, fontsize=9)
        ax.set_xlabel("training iteration")
        ax.set_ylabel("reward per episode")
        ax.grid(alpha=0.3)
    resumed = any(resume_points(j.dir) for j in sweep.jobs)
    suptitle(fig, "Mean episode reward during training" + (
        " (x: resumed from a checkpoint; just after a resume only the short episodes have ended, so the mean dips)"
        if resumed else ""), fontsize=10)
    fig.tight_layout()
    legend_outside(fig, axes, "gait (line style: seed)")
    save_figure(fig, path)
    return path if drew else None


def cot_lines(cells: pd.DataFrame, df: pd.DataFrame) -> pd.DataFrame:
    """The CoT figure's lines: the table cells (analysis.compute.cells.cells) that have a CoT, each at its
    commanded speed, with the cell's mean and interval exactly as the tables print them."""
    vx_of = dict(zip(df["command"], df["vx_cmd"]))
    lines = cells[cells["cot_mean"].notna()].copy()
    lines["vx"] = lines["command"].map(vx_of)
    numeric = ["vx", "cot_mean", "cot_ci_low", "cot_ci_high"]
    lines[numeric] = lines[numeric].astype(float)
    return lines[["mode", "action", "gait", "gait_label", "vx", "cot_mean", "cot_ci_low", "cot_ci_high", "n_cot",
                  "not_gait"]]


def cot_vs_speed(cells: pd.DataFrame, df: pd.DataFrame, path: Path, energy: str) -> Path | None:
    """CoT against commanded speed per setting: each row's table cells joined (mean and 95% interval over
    the runs of the full duration), and each such run as a dot. Aborted runs have no CoT in the tables
    and none here."""
    lines = cot_lines(cells, df)
    if lines.empty:
        return None
    settings = setting_order({Setting(m, a) for m, a in zip(df["mode"], df["action"])})
    fig, axes = plt.subplots(1, len(settings), figsize=(5.5 * len(settings), 4), squeeze=False, sharey=True)
    for ax, setting in zip(axes[0], settings):
        ls = lines[(lines["mode"] == setting.mode) & (lines["action"] == setting.action)]
        runs = df[(df["mode"] == setting.mode) & (df["action"] == setting.action) & df["success"].astype(bool)]
        for gait, _ in GAITS + [(g, g) for g in sorted(set(ls["gait"]) - set(GAIT_LABELS))]:
            g = ls[ls["gait"] == gait].sort_values("vx")
            if g.empty:
                continue
            colour = gait_colour(gait)
            err = np.vstack([g["cot_mean"] - g["cot_ci_low"].fillna(g["cot_mean"]),
                             g["cot_ci_high"].fillna(g["cot_mean"]) - g["cot_mean"]])
            ax.errorbar(g["vx"], g["cot_mean"], yerr=err, lw=1.2, capsize=3, color=colour,
                        label=GAIT_LABELS.get(gait, gait), zorder=2)
            dots = runs[(runs["gait"] == gait) & runs["cot"].notna()]
            ax.scatter(dots["vx_cmd"], dots["cot"], color=colour, s=12, alpha=0.5, zorder=3)
            off = g[g["not_gait"].astype(bool)]
            ax.scatter(off["vx"], off["cot_mean"], facecolors="white", edgecolors=colour, s=70, linewidths=1.5, zorder=4)
        ax.set_title(setting.caption, fontsize=10)
        ax.set_xlabel("commanded forward speed (m/s)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel(f"CoT ({energy} energy), dimensionless")
    suptitle(fig, "Cost of Transport against speed: the tables' cells (mean, 95% interval; hollow: the policy does not "
                  "run the row's gait); dots: each run of the full duration")
    fig.tight_layout()
    legend_outside(fig, axes, "gait")
    save_figure(fig, path)
    return path


def _bars(ax, y: float, on: np.ndarray, t: np.ndarray, dt: float, colour: str, h: float) -> None:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
    spans = [(t[a], (b - a) * dt) for a, b in zip(edges[::2], edges[1::2])]
    if spans:
        ax.broken_barh(spans, (y, h), facecolors=colour, edgecolors="none")


def _number_footfalls(ax, t: np.ndarray, contact: np.ndarray) -> None:
    """Number the first touchdown of each leg after the window opens: the learned footfall order."""
    td = contact[1:] & ~contact[:-1]
    firsts = []
    for leg in LEG_ROWS:
        hits = np.flatnonzero(td[:, LEG_INDEX[leg]])
        if hits.size:
            firsts.append((t[hits[0] + 1], leg))
    for n, (tt, leg) in enumerate(sorted(firsts), start=1):
        y = (len(LEG_ROWS) - 1 - LEG_ROWS.index(leg)) * 1.0 + 0.27
        ax.annotate(str(n), (tt, y), xytext=(tt, y), ha="center", va="center", fontsize=9, fontweight="bold",
                    bbox={"boxstyle": "circle,pad=0.15", "fc": "white", "ec": "black", "lw": 0.8})


def gait_diagram(job: Job, path: Path, command_vx: float = 1.0, window_s: float = 1.5,
                 gait: str | None = None) -> tuple[Path | None, str]:
    """Figure 2 for one job (for a gait set's job, of its member `gait`). Returns (path or None, a note
    on what was drawn or why not)."""
    if job.mcap is None:
        return None, "no eval.mcap"
    log = job.log
    found = episode_at(log, command_vx, gait if job.is_gait_set else None)
    gait = gait or job.gait
    if found is None:
        return None, f"no env at {command_vx:g} m/s{f' on {gait}' if job.is_gait_set else ''} in {job.mcap.name}"
    _, start, steps = found
    if not steps:
        return None, f"{job.mcap.name}: no steps logged"
    dt = start["policy_dt"]
    t = np.array([s["time"] for s in steps]) - dt
    contact = np.array([s["feet"]["contact"] for s in steps], dtype=bool)
    desired = np.array([s["desired_contact"] for s in steps], dtype=bool)
    # show the last window of the run (past the start transient)
    keep = t >= max(0.0, t[-1] + dt - window_s)
    t, contact, desired = t[keep], contact[keep], desired[keep]
    has_ref = gait != "none"
    fig, ax = plt.subplots(figsize=(9, 3.6))
    h = 0.35
    for row, leg in enumerate(reversed(LEG_ROWS)):
        base = row * 1.0
        k = LEG_INDEX[leg]
        if has_ref:
            _bars(ax, base + 0.5, desired[:, k], t, dt, REFERENCE, h)
        _bars(ax, base + 0.1, contact[:, k], t, dt, LEARNED, h)
    _number_footfalls(ax, t, contact)
    ax.set_yticks([r + 0.45 for r in range(len(LEG_ROWS))])
    ax.set_yticklabels(list(reversed(LEG_ROWS)))
    ax.set_xlabel("time in the evaluation run (s)")
    ax.set_xlim(t[0], t[-1] + dt)
    ax.set_ylim(0, len(LEG_ROWS))
    handles = [plt.Rectangle((0, 0), 1, 1, fc=LEARNED)]
    names = ["learned stance"]
    if has_ref:
        handles.insert(0, plt.Rectangle((0, 0), 1, 1, fc=REFERENCE))
        names.insert(0, "reference (desired contact set)")
    # below the time axis: a legend in the title row collides with a long title
    ax.legend(handles, names, loc="upper center", fontsize=8, ncol=2, bbox_to_anchor=(0.5, -0.2), frameon=False)
    match = np.mean(np.all(contact == desired, axis=1)) if has_ref else None
    title = f"{GAIT_LABELS.get(gait, gait)}, {job.setting.caption}, {command_vx:g} m/s"
    if match is not None:
        title += f": measured = desired {100 * match:.0f}% of steps shown"
    ax.set_title(title, loc="left", fontsize=10)
    save_figure(fig, path, tight=False)
    note = "" if log.complete else f"damaged log: {log.note}"
    return path, note
