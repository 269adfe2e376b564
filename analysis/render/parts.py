"""A merged grid's pictures and policies as Markdown: every job's footfall diagrams and animations and
its kept policy, linked where its part keeps them, and what is absent."""

from __future__ import annotations

import os
from pathlib import Path

from analysis.load.parts import JobMedia


def _link(path: Path, out_dir: Path) -> str:
    return Path(os.path.relpath(path, out_dir)).as_posix()


def media_sections(media: list[JobMedia], out_dir: Path) -> list[str]:
    """The diagrams, animations and policies sections (absent ones left out)."""
    lines = []
    diagrams = [(c, p) for m in media for c, p in m.diagrams]
    if diagrams:
        lines += ["## Figure 2: footfalls, from each part's report", ""]
        lines += [f"![{c}]({_link(p, out_dir)})\n\n*{c}*\n" for c, p in diagrams]
    animations = [(c, p) for m in media for c, p in m.animations]
    if animations:
        lines += ["## Animations, from each part's report", ""]
        lines += [f"- [{c}]({_link(p, out_dir)})" for c, p in animations] + [""]
    policies = sorted({m.job: m.policy for m in media if m.policy is not None}.items())
    if policies:
        lines += ["## Policies", "", "Each job's exported policy, kept in its part's report "
                  "(`gait-sweep evaluate FOLDER` evaluates one again):", ""]
        lines += [f"- [{job}]({_link(p, out_dir)}/)" for job, p in policies] + [""]
    return lines


def absent(media: list[JobMedia]) -> list[str]:
    """What the parts lack, one line per part and kind: the jobs with no footfall diagram, no animation
    or no exported policy there, and the parts that are an episodes.csv with no report."""
    lines = []
    for part in sorted({m.part for m in media}):
        mine = [m for m in media if m.part == part]
        jobs = sorted({m.job for m in mine})
        if not any(m.has_report for m in mine):
            lines.append(f"{part.as_posix()}: an episodes.csv with no report beside it: no figures, animations or "
                         f"policies for its {len(jobs)} job(s): {'; '.join(jobs)}")
            continue
        for what, has in (("footfall diagram", lambda m: m.diagrams), ("animation", lambda m: m.animations),
                          ("exported policy", lambda m: m.policy)):
            lacking = [j for j in jobs if not any(has(m) for m in mine if m.job == j)]
            if lacking:
                lines.append(f"{part.as_posix()}: no {what} for {len(lacking)} of its {len(jobs)} job(s): "
                             + "; ".join(lacking))
    return lines
