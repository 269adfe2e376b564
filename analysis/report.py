"""The sweep report: tables, figures, the sweep's configuration and what is missing, as one
self-contained HTML file (figures embedded) and a Markdown summary beside PNG files."""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from analysis.compute import speedcurve, targets
from analysis.compute.cells import cells, commonest, gait_match_by_seed, named_gaits
from analysis.compute.stats import separation_table
from analysis.load.paper import GAIT_LABELS, GAITS, PAPER_COMMANDS
from analysis.load.parts import job_media
from analysis.load.results import episodes, read_episodes, with_energy
from analysis.load.sweep import Sweep, load_sweep, setting_order
from analysis.load.trainlog import save_training
from analysis.render import animation, figures
from analysis.render import speedcurve as speedcurve_render
from analysis.render import targets as targets_render
from analysis.render.page import markdown_page
from analysis.render.parts import absent, media_sections
from analysis.render.tables import (
    render_gait_match_markdown,
    render_markdown,
    render_named_gaits_markdown,
    render_separation_markdown,
    write_tables,
)
from gait_sweep.logs.mcap_log import is_complete
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS
from gait_sweep.run import rundir
from gait_sweep.run.progress import sittings


@dataclass
class Report:
    out_dir: Path
    files: dict[str, Path] = field(default_factory=dict)
    figures: list[tuple[str, Path]] = field(default_factory=list)  # (caption, png)
    animations: list[tuple[str, Path]] = field(default_factory=list)  # (caption, GIF or MP4)
    problems: list[str] = field(default_factory=list)


def _sweep_config(sweep: Sweep) -> list[str]:
    lines = [f"sweep directory: {shown_path(sweep.root)}"]
    recorded = sittings(sweep.root)
    for k, sitting in enumerate(recorded, start=1):
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(sitting.get("start", 0)))
        lines.append(f"sitting {k} ({when}, {sitting.get('jobs', '?')} jobs): " + (" ".join(sitting["overrides"]) or "(none)"))
    if sweep.task_overrides and not recorded:  # a sweep from before sittings were recorded: its last one
        lines.append("command-line overrides (the last sitting's): " + " ".join(sweep.task_overrides))
    for job in sweep.jobs:
        c = job.config
        if c is None:
            lines.append(f"{job.name}: its config does not load ({job.problem})")
            continue
        tr = c.train
        lines.append(f"{job.name}: gait={job.gait} constraints={job.mode} seed={job.seed} reward={c.reward.name} "
                     f"control={c.control.mode} budget={tr.max_iterations} it x {tr.num_envs} envs x "
                     f"{tr.num_steps_per_env} steps")
    return lines


ANIMATION_SPEEDS = tuple(sorted(float(c[0]) for c in PAPER_COMMANDS))  # 1, 2, 3 m/s
# GIF plays everywhere Markdown does; H.264 MP4 is about a quarter of its size, for a grid's 108 clips
ANIMATION_FORMATS = ("gif", "mp4")


def _animations(sweep: Sweep, out_dir: Path, fmt: str = "gif") -> tuple[list[tuple[str, Path]], dict[str, int]]:
    """Each job's evaluation episode at each of the paper's speeds it has, animated from its eval.mcap
    (analysis.render.animation) as a GIF or an MP4; the captions and files, and how many each renderer drew."""
    jobs = [(j, g, speed) for speed in ANIMATION_SPEEDS for j in figures.gait_order(sweep.jobs) if j.mcap is not None
            for g in j.gaits]
    items = [(j.mcap, out_dir / f"anim_{j.setting.slug}_{g}_s{j.seed}_{speed:g}ms.{fmt}", g if j.is_gait_set else None,
              speed) for j, g, speed in jobs]
    done = animation.animate_all(items)  # every speed at once: each log is read once
    out, renderers = [], {}
    for (job, gait, speed), (_, clip, _, _) in zip(jobs, items):
        a = done.get(clip)
        if a is not None:
            renderers[a.renderer] = renderers.get(a.renderer, 0) + 1
            out.append((f"{GAIT_LABELS.get(gait, gait)} ({job.setting.caption}, seed {job.seed}) at "
                        f"{speed:g} m/s, the episode's last {a.seconds:.1f} s", clip))
    return out, renderers


SPEED_SWEEP = rundir.evaluation_stem(overrides=["eval=speed_sweep"])  # what `evaluate SWEEP eval=speed_sweep` writes


def _speed_sweep(root: Path, rep: Report, energy: str, success: str, source: str) -> list[str]:
    """The speed-sweep section (analysis.compute.speedcurve) when the sweep's jobs have one: its Markdown lines;
    the figure and CSV files go into `rep`."""
    from collections import Counter

    # the preset's own files, else the commonest customised one (eval_speed_sweep_num_envs=1, ...)
    stems = Counter(f.stem for pattern in (f"{SPEED_SWEEP}*.json", f"*/{SPEED_SWEEP}*.json") for f in root.glob(pattern))
    if not stems:
        return []
    stem = SPEED_SWEEP if SPEED_SWEEP in stems else stems.most_common(1)[0][0]
    sweep = load_sweep(root, stem)
    have = [j for j in sweep.jobs if (j.eval if source == "eval" else j.mcap) is not None]
    if not have:
        return []
    order = [energy] + [e for e in ENERGY_DEFINITIONS if e != energy]
    by_energy = {e: speedcurve.curves(episodes(sweep, energy=e, success=success, source=source)) for e in order}
    curve = by_energy[energy]
    curve.to_csv(rep.out_dir / "speed_curves.csv", index=False)
    rep.files["speed_curves"] = rep.out_dir / "speed_curves.csv"
    _, cross = speedcurve.cheapest(curve)
    hip = _hip_height(have[0])
    p = speedcurve_render.figure(curve, cross, rep.out_dir / "cot_speed_sweep.png", energy, GAIT_LABELS, hip)
    if p:
        rep.figures.append((f"CoT ({energy}) against commanded and achieved speed, speed sweep of {len(have)} jobs", p))
    return ["## CoT against speed (speed sweep)", "",
            f"From {stem}.json of {len(have)} of {len(sweep.jobs)} jobs (`gait-sweep evaluate "
            f"SWEEP_DIR eval=speed_sweep`); CoT over each speed's successful episodes, all seeds pooled; points "
            f"with a gait match below {speedcurve.LOW_MATCH:g} (not that gait) or an achieved speed more than "
            f"{100 * speedcurve.SPEED_TOLERANCE:.0f}% off the command (not that speed) are left out of minima and "
            "crossovers; a minimum is named only between valid points."
            + (f" Froude number v^2/(g h) with h = {hip:.2f} m, the hip height in the stance." if hip else ""),
            "", *speedcurve_render.markdown(by_energy, GAIT_LABELS, hip)]


def shown_path(path: Path) -> str:
    """A path as a report names it: relative to the working directory when inside it, else as given,
    so that a committed report never carries the absolute path of the machine that built it."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _runs_text(df, job, gait: str, speed: float) -> str:
    """'; its footfalls name a trot (3/3 episodes)': the gait the job's episodes at `speed` run."""
    sel = df[(df["job"] == job.name) & (df["gait"] == gait) & ((df["vx_cmd"] - speed).abs() < 1e-9)]
    named = commonest(sel["runs_gait"])
    if named is None:
        return ""
    return f"; its footfalls name: {named[0].replace('_', ' ')} ({named[1]}/{len(sel)} episodes)"


def _hip_height(job) -> float | None:
    """The hip height of a job's robot in its stance (for Froude numbers); None if its config is unreadable."""
    from gait_sweep.config import ConfigError
    from gait_sweep.run.rundir import load_run_config
    from gait_sweep.sim.robot import hip_height

    try:
        cfg = load_run_config(job.dir)
    except (ConfigError, OSError):
        return None
    return hip_height(cfg.robot, cfg.env)


def _renderer_note(renderers: dict[str, int]) -> str:
    speeds = ", ".join(f"{v:g}" for v in ANIMATION_SPEEDS)
    return (f"Each job's evaluation episode at {speeds} m/s, rendered from its eval.mcap alone: "
            f"{renderers.get('mujoco', 0)} by MuJoCo's offscreen renderer on the logged poses, "
            f"{renderers.get('matplotlib', 0)} by the fallback, a matplotlib side view of the logged link frames "
            "(used where no OpenGL backend works). Front legs blue, hind legs red, left dark, right light; a foot "
            "is yellow while it is on the ground. Under the picture, the footfall strip: the stance of LH, RH, LF "
            "and RF (top to bottom) over the clip, the black line at the frame shown; 25 frames/s, real time.")


def html_from_markdown(md_path: Path, inline: bool = False) -> Path:
    """A report.md's report.html beside it, its figures and animations linked (inline=False: a committed
    example report stays small) or inlined."""
    md_path = Path(md_path)
    text = md_path.read_text()
    title = next((line.lstrip("#").strip() for line in text.splitlines() if line.startswith("# ")), md_path.stem)
    out = md_path.with_suffix(".html")
    out.write_text(markdown_page(text, title, md_path.parent, inline=inline))
    return out


def tables_from_episodes(csvs: list[Path], out_dir: Path | None = None, energy: str = "signed") -> dict[str, Path]:
    """Tables 2-3 (every format), the per-seed tables and the quality targets rebuilt from reports'
    episodes.csv alone, for a sweep whose run directories are not at hand: one file, or several that
    together hold a grid (merged into out_dir's episodes.csv; then out_dir is required). summary.md
    holds it all in one page, beside (never over) a report.md. `energy` names the definition the CSVs
    were made with."""
    csvs = [Path(c) for c in csvs]
    if out_dir is None and len(csvs) > 1:
        raise ValueError(f"{len(csvs)} episodes.csv to merge: name the directory they go to (--out)")
    df = read_episodes(csvs)  # every file checked before anything is written
    if energy != "signed" or f"cot_{energy}" in df and df[f"cot_{energy}"].notna().any():
        df = with_energy(df, energy, ", ".join(str(c) for c in csvs))
    out_dir = Path(out_dir) if out_dir is not None else csvs[0].parent
    table = cells(None, df)
    files = write_tables(table, out_dir, energy)
    if any(c.resolve() != (out_dir / "episodes.csv").resolve() for c in csvs):
        df.to_csv(out_dir / "episodes.csv", index=False)
        files["episodes"] = out_dir / "episodes.csv"
    by_seed, named, sep = gait_match_by_seed(df), named_gaits(df), separation_table(df)
    for name, per_seed in (("gait_match_by_seed", by_seed), ("named_gaits", named), ("separation", sep)):
        per_seed.to_csv(out_dir / f"{name}.csv", index=False)
        files[name] = out_dir / f"{name}.csv"
    md = ["# gait_sweep tables from episodes", "",
          f"{df['job'].nunique()} jobs, {len(df)} episodes, from: " + ", ".join(shown_path(c) for c in csvs), "",
          f"energy definition: {energy}; numbers from: the episodes as their reports wrote them "
          "(footfall diagrams, animations and policies: linked from each part's report)", "",
          render_markdown(table, energy), render_gait_match_markdown(by_seed),
          render_named_gaits_markdown(named), render_separation_markdown(sep),
          targets_render.render_markdown(targets.check_all(df))]
    figure = figures.cot_vs_speed(table, df, out_dir / "cot_vs_speed.png", energy)
    if figure:
        files["cot_vs_speed"] = figure
        cap = f"CoT ({energy}) against commanded speed: the cells of the tables above"
        md += ["## Figures", "", f"![{cap}]({figure.name})", "", f"*{cap}*", ""]
    media = job_media(csvs, [pd.read_csv(c) for c in csvs])
    md += media_sections(media, out_dir)
    missing = absent(media) + sorted({f for f in df["flag"].dropna() if f}) + absent_rows(set(df["gait"]), "these episodes")
    md += ["## Missing or damaged", "", *([f"- {m}" for m in missing] or ["- nothing"])]
    (out_dir / "summary.md").write_text("\n".join(md) + "\n")
    files["summary"] = out_dir / "summary.md"
    files["summary.html"] = html_from_markdown(out_dir / "summary.md", inline=False)
    return files


def keep_policies(sweep: Sweep, out_dir: Path) -> tuple[dict[str, Path], list[str]]:
    """Each evaluated job's exported policy (RUN_DIR/export, written when the job finished) copied into
    out_dir/policies/<job>/ with the evaluation it made (eval.json) and its training curves (training.csv),
    so the report's numbers can be evaluated again, its figures drawn again or its policies taught from
    with no run directory; returns the folders by job and the jobs that have none."""
    kept, problems = {}, []
    for job in sweep.jobs:
        if job.eval is None:
            continue
        src = job.dir / rundir.EXPORT_DIR
        if not all((src / name).is_file() for name in rundir.POLICY_FILES):
            problems.append(f"{job.name}: no exported policy in {src.name}/ (gait-sweep export {job.dir})")
            continue
        folder = out_dir / "policies" / job.name
        folder.mkdir(parents=True, exist_ok=True)
        for name in rundir.POLICY_FILES:
            shutil.copyfile(src / name, folder / name)
        evaluation = job.dir / f"{job.evaluation}.json"
        if evaluation.is_file():  # its checkpoint by name: the path is the run directory's, on its machine
            record = json.loads(evaluation.read_text())
            record["checkpoint"] = Path(str(record.get("checkpoint", ""))).name
            (folder / evaluation.name).write_text(json.dumps(record, indent=2))
        save_training(job.dir, folder)
        kept[job.name] = folder
    return kept, problems


def _write_frame(rep: Report, name: str, frame) -> None:
    frame.to_csv(rep.out_dir / f"{name}.csv", index=False)
    rep.files[name] = rep.out_dir / f"{name}.csv"


def _add_figures(rep: Report, sweep: Sweep, table, df, energy_name: str, diagram_speed: float) -> None:
    """In the paper's order: Figure 2 (footfalls), Figures 3-4 (training), then ours."""
    out_dir = rep.out_dir
    for job in figures.gait_order(sweep.jobs):
        for gait in job.gaits:  # a gait set's job: one diagram per member
            p, note = figures.gait_diagram(job, out_dir / f"gait_{job.setting.slug}_{gait}_s{job.seed}.png",
                                           diagram_speed, gait=gait)
            if p:
                cap = (f"Figure 2: {GAIT_LABELS.get(gait, gait)} ({job.setting.caption}, seed {job.seed}) "
                       f"at {diagram_speed:g} m/s" + _runs_text(df, job, gait, diagram_speed))
                rep.figures.append((cap + (f" [{note}]" if note else ""), p))
            elif note:
                rep.problems.append(f"{job.name}: gait diagram not drawn: {note}")
    for setting in setting_order({j.setting for j in sweep.jobs}):
        p = figures.training_curves(sweep, setting, out_dir / f"training_{setting.slug}.png")
        if p:
            fig_no = {"soft": "Figure 3", "hard": "Figure 4"}.get(setting.mode, "Training")
            rep.figures.append((f"{fig_no}: PPO metrics, {setting.caption}", p))
    p = figures.cot_vs_speed(table, df, out_dir / "cot_vs_speed.png", energy_name)
    if p:
        rep.figures.append((f"CoT ({energy_name}) against commanded speed", p))
    p = figures.training_reward(sweep, out_dir / "training_reward.png")
    if p:
        rep.figures.append(("Mean episode reward during training", p))


def absent_rows(asked: set[str], where: str) -> list[str]:
    """The rows of the paper's Tables 2-3 no job asked for, as one line (none if every row is there)."""
    rows = [label for gait, label in GAITS if gait not in asked]
    return [f"not in {where} (rows of the paper's Tables 2-3): " + ", ".join(rows)] if rows else []


def _add_problems(rep: Report, sweep: Sweep, df) -> None:
    """What is missing or damaged: failed and damaged jobs, missing ones, flagged episodes, absent rows."""
    for job in sweep.jobs:
        if job.problem:
            rep.problems.append(f"{job.name}: {job.problem}")
        rep.problems += [f"{job.name}: {note}" for note in job.damaged_events]
        if job.mcap is not None:
            if not is_complete(job.mcap):  # only a damaged log is decoded here, for what it still holds
                rep.problems.append(f"{job.name}: {job.mcap.name} damaged: {job.log.note}")
        elif job.eval is not None:
            rep.problems.append(f"{job.name}: no eval.mcap (gait diagram and re-analysis unavailable)")
    for m in sweep.missing:
        rep.problems.append(f"{','.join(f'{k}={v}' for k, v in sorted(m.overrides.items()))}: missing ({m.reason})")
    for flag in sorted({f for f in df["flag"] if f}):
        rep.problems.append(flag)
    rep.problems += absent_rows({g for j in sweep.jobs for g in j.gaits} | {m.gait for m in sweep.missing},
                                "this sweep")


POLICIES_TEXT = ("Each evaluated job's chosen policy, exported (policy.onnx, its policy.json sidecar, the MuJoCo model "
                 "policy.xml) beside the evaluation it made: [policies/](policies/). Evaluate them again at any "
                 "command, physics step or gait with `gait-sweep evaluate REPORT/policies [eval.<field>=<value>]`, or "
                 "run one with no training code: `python gait_sweep/policy/replay.py REPORT/policies/<job>/policy.json "
                 "--vx 1`.")


def _report_markdown(rep: Report, sweep: Sweep, head: list[str], sections: list[str], renderers: dict) -> list[str]:
    md = [f"# gait_sweep report: {sweep.root.name}", "", f"sweep: {shown_path(sweep.root)}", "", *head, *sections]
    md += ["## Figures", ""]
    md += [f"![{cap}]({p.name})\n\n*{cap}*\n" for cap, p in rep.figures]
    if rep.animations:
        md += ["## Animations", "", _renderer_note(renderers), ""]
        md += [f"- [{cap}]({p.name})" for cap, p in rep.animations] + [""]
    if "policies" in rep.files:
        md += ["## Policies", "", POLICIES_TEXT, ""]
    md += ["## Sweep configuration", "", "```", *_sweep_config(sweep), "```", "", "## Missing or damaged", ""]
    return md + ([f"- {p}" for p in rep.problems] or ["- nothing"])


def _write_pages(rep: Report, sweep: Sweep, md: list[str], settings: dict, renderers: dict) -> None:
    """report.md, report.html (the Markdown rendered, so the two hold the same report) and report.json."""
    out_dir = rep.out_dir
    (out_dir / "report.md").write_text("\n".join(md) + "\n")
    rep.files["report.md"] = out_dir / "report.md"
    page = markdown_page("\n".join(md), f"gait_sweep report: {sweep.root.name}", out_dir, inline=True)
    (out_dir / "report.html").write_text(page)
    rep.files["report.html"] = out_dir / "report.html"
    (out_dir / "report.json").write_text(json.dumps({
        "sweep": shown_path(sweep.root), **settings,
        "files": {k: p.name for k, p in rep.files.items()}, "figures": [[c, p.name] for c, p in rep.figures],
        "animations": [[c, p.name] for c, p in rep.animations], "animation_renderers": renderers,
        "problems": rep.problems}, indent=2))


def build_report(sweep_dir: Path, out_dir: Path | None = None, energy: str | None = None,
                 success: str = "no_abort", source: str = "eval", diagram_speed: float = 1.0,
                 policies: bool = True, animation_format: str = "gif") -> Report:
    if animation_format not in ANIMATION_FORMATS:  # before any file is written
        raise ValueError(f"animation format {animation_format!r}: one of {', '.join(ANIMATION_FORMATS)}")
    sweep = load_sweep(sweep_dir)
    if out_dir is None:
        default = energy is None and success == "no_abort" and source == "eval"
        suffix = "" if default else f"-{source}-{energy or 'signed'}-{success.replace(':', '')}"
        out_dir = Path(sweep_dir) / f"report{suffix}"
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rep = Report(out_dir=out_dir)
    df = episodes(sweep, energy=energy, success=success, source=source)
    energy_name = energy or "signed"
    table = cells(sweep, df)
    rep.files.update(write_tables(table, out_dir, energy_name))
    by_seed, named, sep = gait_match_by_seed(df), named_gaits(df), separation_table(df)
    for name, frame in (("episodes", df), ("gait_match_by_seed", by_seed), ("named_gaits", named), ("separation", sep)):
        _write_frame(rep, name, frame)
    # positive mechanical work beside the paper's signed estimate (braking credited back): the measure
    # the literature reports for real robots (e.g. Lee et al. 2020)
    extra_energy = "positive" if energy_name != "positive" else None
    extra_table = (cells(sweep, episodes(sweep, energy=extra_energy, success=success, source=source))
                   if extra_energy else None)
    _add_figures(rep, sweep, table, df, energy_name, diagram_speed)
    if policies:
        kept, policy_problems = keep_policies(sweep, out_dir)
        rep.problems += policy_problems
        if kept:
            rep.files["policies"] = out_dir / "policies"
    speed_md = _speed_sweep(Path(sweep_dir), rep, energy_name, success, source)
    rep.animations, renderers = _animations(sweep, out_dir, animation_format)
    _add_problems(rep, sweep, df)

    settings = f"energy definition: {energy_name}; success rule: {success}; numbers from: " + (
        "eval.json" if source == "eval" else "eval.mcap, recomputed")
    # everything below the main tables, in both formats
    sections = [render_markdown(table, energy_name), render_gait_match_markdown(by_seed),
                render_named_gaits_markdown(named), render_separation_markdown(sep),
                targets_render.render_markdown(targets.check_all(df))]
    if extra_table is not None:
        sections += [f"## The same cells under {extra_energy} work", "", render_markdown(extra_table, extra_energy)]
    md = _report_markdown(rep, sweep, [settings, ""], sections + speed_md, renderers)
    _write_pages(rep, sweep, md, {"energy": energy_name, "success": success, "source": source}, renderers)
    return rep
