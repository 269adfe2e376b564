"""Tables 2 and 3 as data: one row per (constraint mode, action space, gait, command), CELL_COLUMNS.

Each cell aggregates the episodes of that gait, mode and command over all seeds: the mean CoT (with
its 95% Student-t interval over seeds x episodes, analysis.compute.stats), the success count (k/n
episodes), a status (success: all succeeded, the paper's green; abort: none did, the paper's orange;
partial; stood; missing, with its reason), the paper's value and our difference to it. Also per seed:
each seed's gait match and the gait its footfalls name. The CSV of these rows is the canonical form;
analysis.render.tables renders it.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.compute.stats import mean_interval
from analysis.compute.targets import MATCH_FLOOR
from analysis.load.paper import GAITS, PAPER_COMMANDS, PAPER_COT
from analysis.load.sweep import Setting, Sweep, setting_order
from gait_sweep.run.outcome import command_label

CELL_COLUMNS = ["table", "mode", "action", "gait", "gait_label", "command", "n", "successes", "cot_mean", "cot_std",
                "cot_ci_low", "cot_ci_high", "n_cot", "n_seeds", "falls", "stood", "fall_times", "gait_match",
                "runs_gait", "not_gait", "status", "paper_cot", "diff", "note"]


def _commands(df: pd.DataFrame) -> list[str]:
    paper = [command_label(c) for c in PAPER_COMMANDS]
    others = df[~df["command"].isin(paper)].sort_values("vx_cmd", ascending=False)
    return paper + list(dict.fromkeys(others["command"]))


def cells(sweep: Sweep | None, df: pd.DataFrame) -> pd.DataFrame:
    """One row per (mode, action space, gait, command) for every setting in the sweep (CELL_COLUMNS).
    Without a sweep (a report's episodes.csv alone), the settings and gaits are the episodes' own."""
    if sweep is None:
        sweep = Sweep(root=Path("."), jobs=[])
        settings = setting_order({Setting(m, a) for m, a in zip(df["mode"], df["action"])})
    else:
        settings = setting_order({j.setting for j in sweep.jobs} | {m.setting for m in sweep.missing})
    commands = _commands(df)
    rows = []
    for setting in settings:
        mode, action = setting.mode, setting.action
        in_setting = df[(df["mode"] == mode) & (df["action"] == action)]
        set_jobs = [j for j in sweep.jobs if j.setting == setting]
        ran = {g for j in set_jobs for g in j.gaits} or set(in_setting["gait"])
        labels = {**dict(GAITS), **{g: lab for j in set_jobs for g, lab in j.gait_labels.items()}}
        gaits = [g for g, _ in GAITS] + sorted(ran - {g for g, _ in GAITS})
        for gait in gaits:
            jobs = [j for j in set_jobs if gait in j.gaits]
            missing = [m for m in sweep.missing if m.setting == setting and m.gait == gait]
            asked = bool(jobs or missing) or gait in set(in_setting["gait"])
            for ci, cmd in enumerate(commands):
                sel = in_setting[(in_setting["gait"] == gait) & (in_setting["command"] == cmd)]
                paper = PAPER_COT.get(mode, {}).get(gait, (None,) * 3)[ci] if ci < 3 else None
                row = {"table": setting.title, "mode": mode, "action": action, "gait": gait,
                       "gait_label": labels.get(gait, gait), "command": cmd, "paper_cot": paper,
                       "n": len(sel), "successes": int(sel["success"].sum())}
                notes = [f"{j.name}: {j.problem}" for j in jobs if j.problem]
                notes += [f"{_ov(m.overrides)}: {m.reason}" for m in missing]
                notes += sorted({f for f in sel["flag"] if isinstance(f, str) and f})
                if len(sel) == 0:
                    if not asked:
                        continue  # not in this sweep at all: no row
                    row.update(cot_mean=None, cot_std=None, cot_ci_low=None, cot_ci_high=None, n_cot=0, n_seeds=0, falls=0,
                               stood=0, fall_times="", gait_match=None,
                               runs_gait=None, not_gait=False, status="missing", diff=None)
                else:
                    row.update(_measured(sel, gait))
                    row["diff"] = (row["cot_mean"] - paper) if (row["cot_mean"] is not None and paper is not None) else None
                    k, n = row["successes"], row["n"]
                    row["status"] = ("success" if k == n else "stood" if k == 0 and row["falls"] == 0
                                     else "abort" if k == 0 else "partial")
                    undefined = int(sel["success"].sum()) - row["n_cot"]
                    if undefined:
                        notes.append(f"CoT not defined for {undefined} of the {k} successful episodes (travelled < threshold)")
                row["note"] = "; ".join(notes)
                rows.append(row)
    return pd.DataFrame(rows, columns=CELL_COLUMNS)


def commonest(names: pd.Series) -> tuple[str, int] | None:
    """The name given most often and how often; a tie is named as one, "mixed: trot 1, canter 1" (most
    first, then alphabetically), with the tied count; None if none given."""
    counts = names.dropna().value_counts()
    if counts.empty:
        return None
    order = sorted(counts.index, key=lambda g: (-counts[g], g))
    top = [g for g in order if counts[g] == counts[order[0]]]
    if len(top) == 1:
        return top[0], int(counts[top[0]])
    return "mixed: " + ", ".join(f"{g} {int(counts[g])}" for g in order), int(counts[top[0]])


def _measured(sel: pd.DataFrame, gait: str) -> dict:
    """A cell's numbers from its episodes. CoT averages the successful episodes only (the runs of the
    full duration): a fall's CoT is the energy of a start divided by a short distance, and averaged in
    it would make a cell of falls look like a gait. The falls are counted and timed beside it. A row
    with a reference whose mean match is below the floor (analysis.compute.targets.MATCH_FLOOR) is marked as
    not performing its gait, with the gait its footfalls name."""
    ok = sel[sel["success"]]
    cot = ok["cot"].dropna().astype(float)
    ci = mean_interval(cot)
    falls = sel[sel["aborted"]]
    match = sel["gait_match"].dropna()
    match = float(match.mean()) if gait != "none" and len(match) else None
    named = commonest(sel["runs_gait"]) if "runs_gait" in sel else None
    return {"cot_mean": float(cot.mean()) if len(cot) else None, "cot_std": float(cot.std(ddof=1)) if len(cot) > 1 else None,
            "cot_ci_low": ci.low, "cot_ci_high": ci.high, "n_cot": len(cot),
            "n_seeds": int(ok.loc[ok["cot"].notna(), "seed"].nunique()) if "seed" in ok else None, "falls": len(falls),
            "stood": int(sel["stood"].astype(bool).sum()) if "stood" in sel else 0,
            "fall_times": ", ".join(f"{t:.2f}" for t in sorted(falls["abort_time_s"].dropna())),
            "gait_match": match, "runs_gait": named[0] if named else None,
            "not_gait": bool(match is not None and match < MATCH_FLOOR)}


def _ov(ov: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in sorted(ov.items()))


def gait_match_by_seed(df: pd.DataFrame) -> pd.DataFrame:
    """Per (mode, action space, gait, command, seed): the evaluated episodes' mean gait match and success
    count, so a cell's mean never hides a seed that does not perform its gait."""
    keys = ["mode", "action", "gait", "command", "seed"]
    with_gait = df[(df["gait"] != "none") & df["gait_match"].notna()]
    if with_gait.empty:
        return pd.DataFrame(columns=keys + ["gait_match", "successes", "n"])
    grouped = with_gait.groupby(keys, sort=False)
    out = grouped.agg(gait_match=("gait_match", "mean"), successes=("success", "sum"), n=("success", "size"))
    return out.reset_index()


def named_gaits(df: pd.DataFrame) -> pd.DataFrame:
    """Per (mode, action space, gait row, command, seed): the gait that the episodes' footfalls name most
    often (gait_sweep.mdp.footfall, Hildebrand's scheme), in how many of the episodes, and of how many."""
    keys = ["mode", "action", "gait", "command", "seed"]
    named = df[df["runs_gait"].notna()]
    if named.empty:
        return pd.DataFrame(columns=keys + ["runs_gait", "k", "n"])
    rows = []
    for key, sel in named.groupby(keys, sort=False):
        top, k = commonest(sel["runs_gait"])
        rows.append(dict(zip(keys, key), runs_gait=top, k=k, n=len(sel)))
    return pd.DataFrame(rows)
