"""One policy for all gaits against one policy per gait as Markdown: the cells side by side, the
targets with their verdicts, and a held-out gait's evaluations."""

from __future__ import annotations

import math
import statistics

from analysis.compute.policies import CellSummary, ComparisonRow, Verdict
from analysis.load.paper import GAIT_LABELS
from analysis.render import markdown as md


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def cell_text(c: CellSummary, against: CellSummary | None = None) -> dict[str, str]:
    """The texts of one side of one cell: per-seed match, k/n ran, speed and CoT over the 10 s runs (and,
    `against` another side, its CoT's difference from that side's)."""
    matches = ", ".join(f"s{seed} {_fmt(m)}" for seed, m in c.matches)
    mean = statistics.fmean(c.cot) if c.cot else None
    cot_text = "-" if not c.cot else (f"{mean:.2f} ± {statistics.stdev(c.cot):.2f}" if len(c.cot) > 1 else f"{mean:.2f}")
    if c.cot and against is not None and against.cot:
        cot_text += f" ({100 * (mean / statistics.fmean(against.cot) - 1):+.1f}%)"
    fell = "" if not c.falls else " (fell: " + ", ".join(f"s{seed} {_fmt(t)} s" for seed, t in c.falls) + ")"
    return {"match": matches, "ran": f"{c.ran}/{c.n}", "speed": _fmt(c.speed), "cot": cot_text + fell}


def render(rows: list[ComparisonRow], verdicts: list[Verdict], held: list[dict], name: str | None) -> str:
    side = ("match by seed", "ran", "speed", "CoT (10 s runs)")
    lines = md.head(["constraints", "gait", "command", *(f"per gait: {s}" for s in side), *(f"one policy: {s}" for s in side)])
    keys = ("match", "ran", "speed", "cot")
    for r in rows:
        a, b = cell_text(r.per_gait), cell_text(r.one, against=r.per_gait)
        lines.append(md.row([r.mode, GAIT_LABELS.get(r.gait, r.gait), f"{r.vx:g} m/s",
                             *(a[k] for k in keys), *(b[k] for k in keys)]))
    lines += ["", *md.table(["target", "required", "measured", "met"],
                            [(v.name, v.required, v.measured, "yes" if v.met else "**no**") for v in verdicts])]
    if name is not None:
        lines += ["", f"Held-out gait `{name}` (never trained on):", ""]
        lines += md.table(["constraints", "seed", "command", "match", "ran", "speed", "CoT"],
                          [(h["mode"], h["seed"], f"{h['vx']:g} m/s", _fmt(h["match"]), h["ran"], _fmt(h["speed"]),
                            _fmt(h["cot"])) for h in sorted(held, key=lambda h: (h["mode"], h["seed"], h["vx"]))])
        if not held:
            lines.append(f"| no eval_gait_{name}.json found | | | | | | |")
    return "\n".join(lines) + "\n"
