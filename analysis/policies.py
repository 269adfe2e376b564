"""One policy for all gaits against one policy per gait, cell by cell.

    python -m analysis.policies PER_GAIT ONE_POLICY [--held-out bound] [--out FILE.md]

PER_GAIT and ONE_POLICY are sweep directories or a report's episodes.csv (the per-gait grid's is
docs/example_report/episodes.csv). A cell is (constraints, gait row, command); for each side it gives
every seed's gait match, the episodes that ran their 10 s (k/n), the mean forward speed of those, and
the CoT (the episodes' own energy definition) over those 10 s runs only, falls counted beside it. The
targets of the comparison follow; --held-out NAME adds each ONE_POLICY job's eval_gait_NAME.json (a
gait the policy never trained on). Reads records only: nothing here simulates.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from analysis.load.paper import GAIT_LABELS, GAITS
from analysis.load.results import episodes
from analysis.load.sweep import load_sweep, mode_order
from analysis.render import markdown as md

MATCH_SPEED = 1.0  # m/s: where the gait match is judged (soft constraints), as analysis.compute.targets does
MATCH_MARGIN = 0.05  # the one policy's match may lie this far below the per-gait row's mean...
STUDENT_MATCH = 0.80  # ...or at least this (a student's own target, not the tables' floor)
SPEED_COMMANDS = (1.0, 2.0)
SPEED_TOLERANCE = 0.10


def load_episodes(source: Path) -> pd.DataFrame:
    """The evaluated episodes of a sweep directory, or of an episodes.csv a report wrote."""
    source = Path(source)
    if source.is_file():
        return pd.read_csv(source)
    return episodes(load_sweep(source))


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def cell_text(cell: pd.DataFrame) -> dict[str, str]:
    """The texts of one side of one cell: per-seed match, k/n ran, speed and CoT over the 10 s runs."""
    ran = cell[cell["success"].astype(bool)]
    matches = ", ".join(f"s{int(r.seed)} {_fmt(r.gait_match)}" for r in cell.sort_values("seed").itertuples())
    cot = ran["cot"].dropna().astype(float)
    cot_text = "-" if cot.empty else (f"{cot.mean():.2f} ± {cot.std(ddof=1):.2f}" if len(cot) > 1 else f"{cot.mean():.2f}")
    falls = cell[~cell["success"].astype(bool)]
    fell = "" if falls.empty else " (fell: " + ", ".join(
        f"s{int(r.seed)} {_fmt(r.abort_time_s)} s" for r in falls.sort_values("seed").itertuples()) + ")"
    return {"match": matches, "ran": f"{len(ran)}/{len(cell)}",
            "speed": _fmt(ran["mean_forward_speed"].mean() if len(ran) else None), "cot": cot_text + fell}


def comparison_rows(per_gait: pd.DataFrame, one: pd.DataFrame) -> list[dict]:
    rows = []
    for mode in mode_order(set(per_gait["mode"]) | set(one["mode"])):
        for gait in [g for g, _ in GAITS]:
            for vx in sorted(set(per_gait["vx_cmd"]) | set(one["vx_cmd"]), reverse=True):
                sides = [df[(df["mode"] == mode) & (df["gait"] == gait) & (df["vx_cmd"] == vx)] for df in (per_gait, one)]
                if all(s.empty for s in sides):
                    continue
                a, b = (cell_text(s) for s in sides)
                rows.append({"mode": mode, "gait": gait, "vx": vx, "per_gait": a, "one": b})
    return rows


@dataclass(frozen=True)
class Verdict:
    name: str
    required: str
    measured: str
    met: bool


def targets(per_gait: pd.DataFrame, one: pd.DataFrame) -> list[Verdict]:
    out = []
    soft1 = lambda df: df[(df["mode"] == "soft") & (df["vx_cmd"] == MATCH_SPEED) & (df["gait"] != "none")]  # noqa: E731
    ref = soft1(per_gait).groupby("gait")["gait_match"].mean()
    short = []
    for r in soft1(one).sort_values(["gait", "seed"]).itertuples():
        need = min(ref.get(r.gait, STUDENT_MATCH) - MATCH_MARGIN, STUDENT_MATCH)
        if not r.gait_match >= need:
            short.append(f"{r.gait} s{int(r.seed)} {r.gait_match:.3f} < {need:.3f}")
    out.append(Verdict("gait match at 1 m/s, soft, every seed",
                       f"within {MATCH_MARGIN} of the per-gait row's mean, or >= {STUDENT_MATCH}",
                       "; ".join(short) or "all rows", not short and not soft1(one).empty))
    for mode in mode_order(set(one["mode"])):
        k_ref = int(per_gait[per_gait["mode"] == mode]["success"].astype(bool).sum())
        n_ref = int((per_gait["mode"] == mode).sum())
        k = int(one[one["mode"] == mode]["success"].astype(bool).sum())
        n = int((one["mode"] == mode).sum())
        # as shares: the two grids may hold different numbers of cells (a partial sweep)
        out.append(Verdict(f"cells run, {mode}", f">= the per-gait grid's {k_ref}/{n_ref}", f"{k}/{n}",
                           n > 0 and n_ref > 0 and k * n_ref >= k_ref * n))
    ran = one[one["success"].astype(bool) & one["vx_cmd"].isin(SPEED_COMMANDS)]
    err = ((ran["mean_forward_speed"] - ran["vx_cmd"]).abs() / ran["vx_cmd"])
    worst = ran.assign(err=err).sort_values("err", ascending=False)
    bad = [f"{r.mode} {r.gait} s{int(r.seed)} at {r.vx_cmd:g}: {r.mean_forward_speed:.2f} m/s"
           for r in worst.itertuples() if r.err > SPEED_TOLERANCE]
    out.append(Verdict("speed at 1 and 2 m/s (cells that ran)", f"within {SPEED_TOLERANCE:.0%} of the command",
                       f"worst {err.max():.1%} over {len(ran)} cells" + ("; " + "; ".join(bad) if bad else "")
                       if len(ran) else "no cell ran", not bad and len(ran) > 0))
    return out


def held_out_rows(one_sweep: Path, name: str) -> list[dict]:
    """Each job's evaluation on gait `name` (eval_gait_<name>.json, any duration prefix)."""
    from gait_sweep.run.rundir import read_eval

    rows = []
    for job in load_sweep(one_sweep).jobs:
        for path in sorted(job.dir.glob(f"eval*_gait_{name}.json")):
            ev = read_eval(path)
            for c in ev.commands:
                cot = [r.cot[ev.energy_default] for r in c.runs if not r.aborted and r.cot[ev.energy_default] is not None]
                rows.append({"job": job.name, "mode": job.mode, "seed": job.seed, "vx": c.vx,
                             "match": c.gait_match, "ran": f"{c.success}/{c.episodes}", "speed": c.mean_forward_speed,
                             "cot": sum(cot) / len(cot) if cot else None, "file": path.name})
    return rows


def render(rows: list[dict], verdicts: list[Verdict], held: list[dict], name: str | None) -> str:
    side = ("match by seed", "ran", "speed", "CoT (10 s runs)")
    lines = md.head(["constraints", "gait", "command", *(f"per gait: {s}" for s in side), *(f"one policy: {s}" for s in side)])
    for r in rows:
        a, b = r["per_gait"], r["one"]
        keys = ("match", "ran", "speed", "cot")
        lines.append(md.row([r["mode"], GAIT_LABELS.get(r["gait"], r["gait"]), f"{r['vx']:g} m/s",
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


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.policies", description=__doc__.splitlines()[0])
    ap.add_argument("per_gait", type=Path, help="the per-gait grid: a sweep directory or an episodes.csv")
    ap.add_argument("one_policy", type=Path, help="the one-policy grid: a sweep directory or an episodes.csv")
    ap.add_argument("--held-out", default=None, help="a gait name: add each job's eval_gait_<name>.json")
    ap.add_argument("--out", type=Path, default=None, help="write the Markdown here (default: print it)")
    args = ap.parse_args(argv)
    per_gait, one = load_episodes(args.per_gait), load_episodes(args.one_policy)
    held = held_out_rows(args.one_policy, args.held_out) if args.held_out and args.one_policy.is_dir() else []
    text = render(comparison_rows(per_gait, one), targets(per_gait, one), held, args.held_out)
    if args.out:
        args.out.write_text(text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")


if __name__ == "__main__":
    main()
