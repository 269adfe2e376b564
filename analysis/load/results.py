"""Per-episode results of a sweep as one pandas table, from eval.json or recomputed from eval.mcap.

`episodes(sweep)` reads what each job's evaluation wrote (eval.json). `episodes(sweep, energy=...,
success=..., source="mcap")` re-analyses: every CoT is recomputed from the per-step MCAP log (the
physics sub-steps' torques and joint positions, gait_sweep.mdp.energy.logged_energy) under the chosen
energy definition and success rule, with no simulation. A damaged log is read as far as it goes and
its rows are flagged.

Success rules:
  no_abort      the episode ran its full duration without an abort (the paper's green cells)
  speed:<tol>   no abort and the mean forward speed within tol (a fraction) of the command
Under either, an episode that ran its full duration at less than eval.min_speed_fraction of its command
(recorded in eval.json; STOOD_FRACTION for older files) "stood": it did not track the command, so it is
no success and has no CoT in the tables.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.load.sweep import Job, Sweep
from gait_sweep.config import EvalConfig
from gait_sweep.logs.mcap_log import logged_episodes
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, cost_of_transport, logged_energy
from gait_sweep.mdp.footfall import TRANSIENT_S, Footfall, classify
from gait_sweep.run.outcome import STOOD_FRACTION, command_label, stood

COLUMNS = ["mode", "action", "gait", "seed", "job", "command", "vx_cmd", "episode", "success", "aborted", "abort_reason",
           "abort_time_s", "time_s", "mean_forward_speed", "distance_m", "energy_j", "cot", "gait_match",
           "runs_gait", "footfall_sample_s", "source", "flag", "stood", *(f"energy_{k}_j" for k in ENERGY_DEFINITIONS),
           *(f"cot_{k}" for k in ENERGY_DEFINITIONS)]


def parse_success(rule: str):
    """A success rule by name (module docstring) as a function of one episode's row."""
    if rule == "no_abort":
        return lambda row: not row["aborted"]
    if rule.startswith("speed:"):
        try:
            tol = float(rule.split(":", 1)[1])
        except ValueError:
            raise ValueError(f"success rule {rule!r}: speed:<fraction>, e.g. speed:0.1") from None
        return lambda row: (not row["aborted"]) and abs(row["mean_forward_speed"] - row["vx_cmd"]) <= tol * max(
            abs(row["vx_cmd"]), 1e-9)
    raise ValueError(f"success rule {rule!r}: one of no_abort, speed:<fraction>")


def _rows_from_eval(job: Job, energy: str) -> list[dict]:
    rows = []
    for c in job.eval.commands:
        for k, r in enumerate(c.runs):
            rows.append({
                "command": command_label(c.command), "vx_cmd": c.vx, "episode": k,
                "aborted": r.aborted, "abort_reason": r.abort_reason, "abort_time_s": r.abort_time_s,
                "time_s": r.time_s, "mean_forward_speed": r.mean_forward_speed, "distance_m": r.distance_m,
                "energy_j": r.energy_j[energy], "cot": r.cot[energy], "gait_match": r.gait_match,
                "runs_gait": r.runs_gait, "footfall_sample_s": (r.footfall or {}).get("sample_s"),
                "source": f"{job.evaluation}.json", "flag": "", "gait": c.gait or job.gait,
                **{f"energy_{k}_j": r.energy_j[k] for k in ENERGY_DEFINITIONS},
                **{f"cot_{k}": r.cot[k] for k in ENERGY_DEFINITIONS},
            })
    return rows


def _rows_from_mcap(job: Job, energy: str) -> list[dict]:
    log = job.log
    flag = "" if log.complete else f"damaged log: {log.note}"
    # the run's own settings: its eval.json's, else its config's (the schema's defaults where absent)
    ev = job.eval
    cfg_eval = job.config.eval if job.config else EvalConfig()
    min_d = ev.min_distance_m if ev else cfg_eval.min_distance_m
    duration = ev.duration_s if ev else cfg_eval.duration_s
    labels = log.metadata.get("gait_sweep.envs", {})
    per_command: dict[tuple[str, str], int] = {}
    rows = []
    for env_name in sorted(labels, key=lambda s: int(s[3:])):
        env = int(env_name[3:])
        eps = logged_episodes(log, env)
        if not eps:
            continue
        start, steps = eps[0]  # the evaluated episode; later ones follow an abort's reset
        cut = next((i for i, s in enumerate(steps) if s["aborts"]), None)
        if cut is not None:
            steps = steps[: cut + 1]
        if not steps:
            continue
        cmd = start["command"]
        # a gait set's env label starts with its member gait ("trot 1,0,0 #0", gait_sweep.run.evaluate)
        gait = labels[env_name].split(" ", 1)[0] if job.is_gait_set else job.gait
        label = command_label(cmd)
        k = per_command.get((gait, label), 0)
        per_command[(gait, label)] = k + 1
        tau = np.concatenate([s["substeps"]["joint_torque"] for s in steps])
        q = np.concatenate([s["substeps"]["joint_position"] for s in steps])
        every = {k: logged_energy(start["start_joint_position"], tau, q, k) for k in ENERGY_DEFINITIONS}
        e = every[energy]
        d = float(np.linalg.norm(np.subtract(steps[-1]["base"]["position"][:2], start["start_position"][:2])))
        time_s = steps[-1]["time"]
        aborted = cut is not None
        if not aborted and time_s < duration - 1e-6:
            # the log was cut before this episode ended: neither a success nor an abort is known, and
            # its energy and distance are partial, so it is left out and the job says so
            cut_note = f"{env_name} ({label}): log ends at {time_s:.2f} s of {duration:g} s, episode left out"
            job.problem = f"{job.problem}; {cut_note}" if job.problem else cut_note
            continue
        row_flag = flag
        footfall = logged_footfall(start, steps)
        rows.append({
            "command": label, "vx_cmd": float(cmd[0]), "episode": k, "aborted": aborted,
            "abort_reason": ",".join(steps[-1]["aborts"]) if aborted else "",
            "abort_time_s": time_s if aborted else None, "time_s": time_s,
            "mean_forward_speed": float(np.mean([s["base"]["lin_vel"][0] for s in steps])),
            "distance_m": d, "energy_j": e, "cot": cost_of_transport(e, start["mass"], d, min_distance=min_d),
            "gait_match": float(np.mean([s["gait_match"] for s in steps])),
            "runs_gait": footfall.gait, "footfall_sample_s": footfall.sample_s,
            "source": job.mcap.name, "flag": row_flag, "gait": gait,
            **{f"energy_{k}_j": v for k, v in every.items()},
            **{f"cot_{k}": cost_of_transport(v, start["mass"], d, min_distance=min_d) for k, v in every.items()},
        })
    return rows


def logged_footfall(start: dict, steps: list[dict], transient_s: float = TRANSIENT_S) -> Footfall:
    """The footfalls of logged steps of one episode (its gait_sweep.Episode and gait_sweep.Step
    messages), from their physics steps' contacts where the log has them (as the evaluation names
    them), else from their policy steps'."""
    if all("foot_contact" in s["substeps"] for s in steps):
        contact = np.concatenate([s["substeps"]["foot_contact"] for s in steps]).astype(bool)
        return classify(contact, start["physics_dt"], transient_s)
    return classify(np.array([s["feet"]["contact"] for s in steps], dtype=bool), start["policy_dt"], transient_s)


def _speed_fraction(job: Job) -> float:
    """The job's own eval.min_speed_fraction: its eval.json's, its config's, else STOOD_FRACTION."""
    if job.eval is not None and job.eval.min_speed_fraction is not None:
        return job.eval.min_speed_fraction
    return job.config.eval.min_speed_fraction if job.config else STOOD_FRACTION


def episodes(sweep: Sweep, energy: str | None = None, success: str = "no_abort", source: str = "eval") -> pd.DataFrame:
    """One row per evaluated episode of every job (COLUMNS). source: eval (eval.json) or mcap (recompute);
    energy: a gait_sweep.mdp.energy definition (default: each run's eval.energy, the paper's signed)."""
    if energy is not None and energy not in ENERGY_DEFINITIONS:
        raise ValueError(f"energy {energy!r}: one of {list(ENERGY_DEFINITIONS)}")
    is_success = parse_success(success)
    rows = []
    for job in sweep.jobs:
        e = energy or (job.eval.energy_default if job.eval else (job.config.eval if job.config else EvalConfig()).energy)
        if source == "mcap":
            if job.mcap is None:
                continue
            try:
                job_rows = _rows_from_mcap(job, e)
            except Exception as exc:  # noqa: BLE001 - one unreadable log must not sink the report
                job.problem = job.problem or f"{job.mcap.name} unreadable ({type(exc).__name__}: {exc})"
                continue
        elif job.eval is not None:
            job_rows = _rows_from_eval(job, e)
        else:
            continue
        for r in job_rows:
            r.update(mode=job.mode, action=job.action, seed=job.seed, job=job.name)
            r["stood"] = bool(stood(r["aborted"], r["mean_forward_speed"], r["vx_cmd"], _speed_fraction(job)))
            r["success"] = bool(is_success(r)) and not r["stood"]
            rows.append(r)
    return pd.DataFrame(rows, columns=COLUMNS)


# the columns a table needs; runs_gait, flag and footfall_sample_s came later and are filled in when absent
_REQUIRED = ("mode", "action", "gait", "seed", "job", "command", "vx_cmd", "episode", "success", "aborted", "cot",
             "gait_match")


def with_energy(df: pd.DataFrame, energy: str, where: str) -> pd.DataFrame:
    """The episodes with `energy` and `cot` under another energy definition, from the columns every report
    writes since it carried them all (energy_<definition>_j, cot_<definition>); `where` names the files."""
    cols = [f"energy_{energy}_j", f"cot_{energy}"]
    missing = [c for c in cols if c not in df or df[c].isna().all()]
    if missing:
        raise ValueError(f"{where}: no column {', '.join(missing)} (a report from before every energy definition was "
                         f"kept); rebuild it from its sweep with --energy {energy}")
    return df.assign(energy_j=df[cols[0]], cot=df[cols[1]])


_NUMERIC = ("seed", "vx_cmd", "episode", "abort_time_s", "time_s", "mean_forward_speed", "distance_m", "energy_j", "cot",
            "gait_match", "footfall_sample_s", *(f"energy_{k}_j" for k in ENERGY_DEFINITIONS),
            *(f"cot_{k}" for k in ENERGY_DEFINITIONS))
_BOOLEAN = ("success", "aborted", "stood")


def _checked_types(df: pd.DataFrame, path: Path) -> pd.DataFrame:
    """The file's number and true/false columns as such; the first cell that is neither names the file,
    its column and its line."""
    out = df.copy()
    for col in (c for c in _NUMERIC if c in df):
        values = pd.to_numeric(df[col], errors="coerce")
        bad = values.isna() & df[col].notna()
        if bad.any():
            i = int(bad.to_numpy().nonzero()[0][0])
            raise ValueError(f"{path}: column {col}, line {i + 2}: {df[col].iloc[i]!r} is not a number")
        out[col] = values
    for col in (c for c in _BOOLEAN if c in df):
        text = df[col].astype(str).str.strip().str.lower()
        bad = ~text.isin(["true", "false", "1", "0", "1.0", "0.0"]) & (df[col].notna() | (col != "stood"))
        if bad.any():
            i = int(bad.to_numpy().nonzero()[0][0])
            raise ValueError(f"{path}: column {col}, line {i + 2}: {df[col].iloc[i]!r} is not True or False")
        values = text.isin(["true", "1", "1.0"])
        out[col] = values.where(df[col].notna()) if col == "stood" else values  # stood: absent in older rows
    return out


def read_episodes(paths: list[Path]) -> pd.DataFrame:
    """The episodes of one or more reports' episodes.csv as one table, for a grid whose jobs were
    analysed in parts (sweeps on two machines, a job rerun after its sweep's directories were gone).
    Every file is checked before any is used: a file that is not a report's episodes, or a job that
    two files both hold (its cells would average two runs of one seed), is an error naming them."""
    frames, owner = [], {}
    for path in map(Path, paths):
        try:
            df = pd.read_csv(path)
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise ValueError(f"{path}: not readable as a report's episodes.csv ({exc})") from None
        missing = [c for c in _REQUIRED if c not in df]
        if missing:
            raise ValueError(f"{path}: not a report's episodes.csv (no column {', '.join(missing)})")
        df = _checked_types(df, path)
        for job in dict.fromkeys(df["job"]):
            if job in owner:
                raise ValueError(f"{path}: job {job} is also in {owner[job]}; drop it from one of them")
            owner[job] = path
        frames.append(df)
    out = pd.concat(frames, ignore_index=True)
    for col in ("runs_gait", "flag", "footfall_sample_s"):
        if col not in out:
            out[col] = None
    if "mean_forward_speed" in out:  # rows of older reports, which counted a run that stood as a success
        missing = out["stood"].isna() if "stood" in out else pd.Series(True, index=out.index)
        calc = pd.Series(stood(out["aborted"], out["mean_forward_speed"], out["vx_cmd"]), index=out.index)
        out["stood"] = calc.where(missing, out.get("stood", calc)).astype(bool)
        out["success"] = out["success"].astype(bool) & ~(missing & calc)
    return out[[c for c in COLUMNS if c in out] + [c for c in out if c not in COLUMNS]]
