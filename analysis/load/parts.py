"""The parts of a grid analysed apart (each part a report folder, or a bare episodes.csv): per job, the
figures and animations its part's report drew and the policy it kept, so that the merged tables come
with every picture and policy that exists and a list of what does not."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

REPORT_RECORD = "report.json"  # what build_report writes beside report.md: its figures and animations


@dataclass(frozen=True)
class JobMedia:
    """What a merged grid's job has in its part's folder."""

    job: str
    part: Path  # the folder of the episodes.csv the job came from
    has_report: bool  # the part is a report (figures and animations drawn), not a bare episodes.csv
    diagrams: tuple[tuple[str, Path], ...]  # (caption, file): its footfall diagrams
    animations: tuple[tuple[str, Path], ...]
    policy: Path | None  # its exported policy's folder (policies/<job>/)


def _report(folder: Path) -> dict | None:
    try:
        return json.loads((folder / REPORT_RECORD).read_text())
    except (OSError, ValueError):
        return None


def _prefix(row) -> str:
    """A job's file names in its report: <kind>_<mode>_<action>_<gait>_s<seed>; a gait set's member's
    files carry the member's gait and its set's action space."""
    return f"{row.mode}_{str(row.action).removesuffix('_set')}_{row.gait}_s{int(row.seed)}"


def _named(items, kind: str, prefix: str, folder: Path) -> tuple[tuple[str, Path], ...]:
    stem = f"{kind}_{prefix}"
    return tuple((caption, folder / name) for caption, name in items
                 if (name.startswith(stem + "_") or name.startswith(stem + ".")) and (folder / name).is_file())


def job_media(sources: list[Path], parts: list[pd.DataFrame]) -> list[JobMedia]:
    """Every job of every part (sources[i]'s episodes are parts[i]), in the order the parts list them."""
    out = []
    for csv, df in zip(sources, parts):
        folder = Path(csv).parent
        record = _report(folder) or {}
        figures, animations = record.get("figures", []), record.get("animations", [])
        for row in df.drop_duplicates(["job", "gait"]).itertuples():
            prefix = _prefix(row)
            policy = folder / "policies" / str(row.job)
            out.append(JobMedia(job=str(row.job), part=folder, has_report=bool(record),
                                diagrams=_named(figures, "gait", prefix, folder),
                                animations=_named(animations, "anim", prefix, folder),
                                policy=policy if (policy / "policy.json").is_file() else None))
    return out
