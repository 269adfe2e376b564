"""Tables 2 and 3 rendered from their cells (analysis.compute.cells): Markdown, LaTeX and HTML, one
table per setting, each cell its mean CoT, interval, status and marker for a policy that does not run
its gait; and the per-seed tables (gait match, named gaits, seeds needed to tell rows apart).
"""

from __future__ import annotations

import html
import re
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.compute.stats import LEVEL
from analysis.load.paper import ACTIONS, GAITS, PAPER_COMMANDS, PAPER_NONE_GAIT
from analysis.load.sweep import Setting, setting_order
from analysis.render import markdown as md
from gait_sweep.run.outcome import command_label

# a cell whose policy does not run its gait: hatched over its status colour (HTML), hollow markers (figures)
NOT_GAIT_STYLE = "background-image:repeating-linear-gradient(45deg,transparent 0 6px,rgba(0,0,0,.22) 6px 8px)"
NOT_GAIT_MARK = re.compile(r"\[(not [^\]]*|[a-z ]+ footfalls, off the reference's timing[^\]]*)\]")
STATUS_COLOUR = {"success": "#c6efce", "abort": "#f8cbad", "partial": "#ffeb9c", "stood": "#bdd7ee",
                 "missing": "#d9d9d9"}


def _cell_text(r) -> str:
    """'0.73 [0.68, 0.78] (partial 14/15; falls at 0.42 s) [not pace: match 0.13, runs canter]': the mean
    and its 95% interval over the episodes of the full duration (analysis.compute.stats)."""
    if r["status"] == "missing":
        return "missing"
    if not _num(r["cot_mean"]):
        cot = "n/d"
    else:
        ci = f" [{r['cot_ci_low']:.2f}, {r['cot_ci_high']:.2f}]" if _num(r["cot_ci_low"]) else ""
        cot = f"{r['cot_mean']:.2f}{ci}"
    falls = f"; falls at {r['fall_times']} s" if r["falls"] and r["fall_times"] else ""
    stood = int(r.get("stood") or 0)
    if r["status"] == "stood":
        text = f"{cot} (stood {stood}/{r['n']}{falls})"
    else:
        text = f"{cot} ({r['status']} {r['successes']}/{r['n']}{falls}{f'; stood {stood}' if stood else ''})"
    if r["not_gait"]:
        text += f" [{not_gait_text(r['gait'], r['gait_label'], r['runs_gait'], r['gait_match'])}]"
    return text


def not_gait_text(gait: str, label: str, runs: str | None, match: float) -> str:
    """What the classifier saw in a cell whose match is below the floor, in words that cannot contradict
    each other: its own gait's footfalls off the reference's timing, another gait, or a tie."""
    named = str(runs).replace("_", " ") if isinstance(runs, str) else None
    if runs == gait:
        return f"{named} footfalls, off the reference's timing (match {match:.2f})"
    if named is None:
        return f"not {label.lower()}: match {match:.2f}, footfalls not classified in this record"
    if named.startswith("mixed: "):
        return f"not {label.lower()}: footfalls {named} (match {match:.2f})"
    return f"not {label.lower()}: {named} footfalls (match {match:.2f})"


def _num(x) -> bool:
    return x is not None and not (isinstance(x, float) and np.isnan(x))


def _paper_text(r) -> str:
    if not _num(r["paper_cot"]):
        return "-"
    return f"{r['paper_cot']:.2f}" + (f" ({r['diff']:+.2f})" if _num(r["diff"]) else "")


def _direction(values: list[float]) -> str:
    steps = np.diff(values)
    if np.all(steps == 0):
        return "is flat"
    if np.all(steps >= 0):
        return "rises"
    if np.all(steps <= 0):
        return "falls"
    return "is not monotonic"


def speed_trends(table_cells: pd.DataFrame) -> str:
    """How each row's CoT moves from 1 to 2 to 3 m/s, ours (cells of full runs only) beside the paper's."""
    up = [command_label(c) for c in reversed(PAPER_COMMANDS)]
    lines = []
    for gait_label, g in table_cells.groupby("gait_label", sort=False):
        by_cmd = {r["command"]: r for _, r in g.iterrows()}
        if not all(c in by_cmd for c in up):
            continue
        ours = [by_cmd[c]["cot_mean"] for c in up]
        paper = [by_cmd[c]["paper_cot"] for c in up]
        gaps = [f"{PAPER_COMMANDS[::-1][i][0]:g} m/s" for i, v in enumerate(ours) if not _num(v)]
        text = (f"ours not comparable (no 10 s run at {', '.join(gaps)})" if gaps else
                f"ours {_direction(ours)} ({' -> '.join(f'{v:.2f}' for v in ours)})")
        if all(_num(p) for p in paper):
            text += f", the paper's {_direction(paper)} ({' -> '.join(f'{p:.2f}' for p in paper)})"
        lines.append(f"{gait_label}: {text}")
    return "; ".join(lines)


def _layout(cells_df: pd.DataFrame):
    """Each table as (title, commands, rows, its cells), a row being (gait label, [cell or None per command]),
    in the order the cells were built: what every rendering walks."""
    for table, t in cells_df.groupby("table", sort=False):
        commands = list(dict.fromkeys(t["command"]))
        rows = []
        for gait_label, g in t.groupby("gait_label", sort=False):
            by_cmd = {r["command"]: r for _, r in g.iterrows()}
            rows.append((gait_label, [by_cmd.get(c) for c in commands]))
        yield table, commands, rows, t


def render_markdown(cells_df: pd.DataFrame, energy: str) -> str:
    out = []
    for table, commands, rows, t in _layout(cells_df):
        out.append(f"### {table}: CoT ({energy} energy) over the runs of the full duration, ours [{LEVEL:.0%} interval "
                   "over seeds x episodes] (status k/n ran; the falls' times) | paper (ours - paper)\n")
        out += md.head(["gait", *(f"{c} {side}" for c in commands for side in ("ours", "paper"))])
        for gait_label, cells_of_row in rows:
            cells_txt = []
            for r in cells_of_row:
                cells_txt += [_cell_text(r), _paper_text(r)] if r is not None else ["", ""]
            out.append(md.row([gait_label, *cells_txt]))
        trends = speed_trends(t)
        if trends:
            out.append(f"\nCoT from 1 to 2 to 3 m/s: {trends}.")
        notes = [f"- {r['gait_label']} {r['command']}: {r['note']}" for _, r in t.iterrows() if r["note"]]
        if notes:
            out.append("\nNotes:\n" + "\n".join(notes))
        out.append("")
    return "\n".join(out)


LATEX_SPECIALS = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                  "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def latex_escape(text: str) -> str:
    """Text as LaTeX prints it literally (a gait's label, a table's caption)."""
    return "".join(LATEX_SPECIALS.get(ch, ch) for ch in str(text))


def render_latex(cells_df: pd.DataFrame, energy: str) -> str:
    """A tabular per table; needs \\usepackage[table]{xcolor} for the cell colours."""
    colour = {"success": "green!25", "abort": "orange!40", "partial": "yellow!40", "stood": "cyan!20",
              "missing": "gray!25"}
    out = ["% requires \\usepackage[table]{xcolor}"]
    for table, commands, rows, _ in _layout(cells_df):
        out.append(f"% {latex_escape(table)}: CoT ({energy} energy) over the runs of the full duration, "
                   f"[{LEVEL:.0%} interval over seeds x episodes]; paper value in parentheses")
        out.append("\\begin{tabular}{l" + "c" * len(commands) + "}")
        out.append("\\hline")
        out.append("Command & " + " & ".join(f"$\\{c[:-1]}\\}}$" for c in commands) + " \\\\")
        out.append("\\hline")
        for gait_label, cells_of_row in rows:
            parts = []
            for r in cells_of_row:
                if r is None:
                    parts.append("")
                    continue
                txt = latex_escape(_cell_text(r)).replace("±", "$\\pm$")
                if _num(r["paper_cot"]):
                    txt += f" ({r['paper_cot']:.2f})"
                parts.append(f"\\cellcolor{{{colour[r['status']]}}}{txt}")
            out.append(f"{latex_escape(gait_label)} & " + " & ".join(parts) + " \\\\")
        out.append("\\hline")
        out.append("\\end{tabular}")
        out.append("")
    return "\n".join(out)


def render_html(cells_df: pd.DataFrame, energy: str) -> str:
    out = []
    for table, commands, rows, t in _layout(cells_df):
        out.append(f"<h3>{html.escape(table)}: CoT ({html.escape(energy)} energy) over the runs of the full "
                   f"duration [{LEVEL:.0%} interval over seeds x episodes]; falls counted and timed beside it</h3>")
        out.append("<table class='cot'><tr><th>Command</th>" +
                   "".join(f"<th>{html.escape(c)}</th><th>paper</th>" for c in commands) + "</tr>")
        for gait_label, cells_of_row in rows:
            tds = []
            for r in cells_of_row:
                if r is None:
                    tds.append("<td></td><td></td>")
                    continue
                title = html.escape(r["note"] or r["status"], quote=True)
                hatch = f";{NOT_GAIT_STYLE}" if r["not_gait"] else ""
                tds.append(f"<td style='background-color:{STATUS_COLOUR[r['status']]}{hatch}' title='{title}'>"
                           f"{html.escape(_cell_text(r))}</td><td>{html.escape(_paper_text(r))}</td>")
            out.append(f"<tr><th>{html.escape(gait_label)}</th>{''.join(tds)}</tr>")
        out.append("</table>")
        trends = speed_trends(t)
        if trends:
            out.append(f"<p>CoT from 1 to 2 to 3 m/s: {html.escape(trends)}.</p>")
        notes = [(r["gait_label"], r["command"], r["note"]) for _, r in t.iterrows() if r["note"]]
        if notes:
            out.append("<ul class='notes'>" + "".join(
                f"<li>{html.escape(g)} {html.escape(c)}: {html.escape(n)}</li>" for g, c, n in notes) + "</ul>")
    legend = " ".join(f"<span style='background:{c};padding:0 6px'>{s}</span>" for s, c in STATUS_COLOUR.items())
    out.append(f"<p>Cell colours: {legend}; <span style='{NOT_GAIT_STYLE};padding:0 6px'>hatched</span>: the policy "
               "does not run the row's gait (its marker in brackets). Paper column: its Tables 2-3 value (ours - paper).</p>")
    return "\n".join(out)


def write_tables(cells_df: pd.DataFrame, out_dir: Path, energy: str) -> dict[str, Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"csv": out_dir / "tables.csv", "md": out_dir / "tables.md", "tex": out_dir / "tables.tex",
             "html": out_dir / "tables.html"}
    cells_df.to_csv(paths["csv"], index=False)
    paths["md"].write_text(render_markdown(cells_df, energy))
    paths["tex"].write_text(render_latex(cells_df, energy))
    paths["html"].write_text(render_html(cells_df, energy))
    return paths


def _per_seed_markdown(by_seed: pd.DataFrame, head: list[str], seed_text, paper=None) -> str:
    """One row per (mode, action space, gait row), one column per command, each cell the seeds' texts
    (seed_text(row) for each seed's row); with `paper(mode, gait)`, a last column for the paper."""
    if by_seed.empty:
        return ""
    commands = [c for c in (command_label(p) for p in PAPER_COMMANDS) if c in set(by_seed["command"])]
    commands += sorted(set(by_seed["command"]) - set(commands))
    out = head + md.head(["constraints", "actions", "gait", *commands, *(["paper"] if paper else [])])
    settings = setting_order({Setting(m, a) for m, a in zip(by_seed["mode"], by_seed["action"])})
    for setting in settings:
        in_setting = by_seed[(by_seed["mode"] == setting.mode) & (by_seed["action"] == setting.action)]
        for gait in [g for g, _ in GAITS] + sorted(set(in_setting["gait"]) - {g for g, _ in GAITS}):
            sel = in_setting[in_setting["gait"] == gait]
            if sel.empty:
                continue
            texts = [", ".join(seed_text(r) for r in sel[sel["command"] == c].sort_values("seed").itertuples())
                     for c in commands]
            last = [paper(setting.mode, gait)] if paper else []
            out.append(md.row([setting.mode, ACTIONS.get(setting.action, setting.action), dict(GAITS).get(gait, gait),
                               *texts, *last]))
    return "\n".join(out) + "\n"


def render_gait_match_markdown(by_seed: pd.DataFrame) -> str:
    """One row per (mode, action space, gait), one column per command: each seed's match and outcome."""
    return _per_seed_markdown(
        by_seed, ["### Gait match per seed (fraction of policy steps in the desired contact set; k/n ran 10 s)\n"],
        lambda r: f"s{int(r.seed)} {r.gait_match:.2f} ({int(r.successes)}/{int(r.n)})")


def render_named_gaits_markdown(named: pd.DataFrame) -> str:
    """One row per (mode, action space, gait row), one column per command: each seed's named gait, and
    the paper's (a row's own gait; for the row without a reference, what the paper says it settled into)."""
    def paper(mode: str, gait: str) -> str:
        return PAPER_NONE_GAIT.get(mode, "") if gait == "none" else dict(GAITS).get(gait, gait).lower()

    return _per_seed_markdown(
        named, ["### The gait each policy runs (its footfalls named by Hildebrand's scheme; k/n episodes)\n",
                "The paper's policies without a gait reference settle into a trot (soft) or a canter (hard).\n"],
        lambda r: f"s{int(r.seed)} {r.runs_gait.replace('_', ' ')} {r.k}/{r.n}", paper)


def render_separation_markdown(sep: pd.DataFrame) -> str:
    """Per setting, one row per pair of gait rows, one column per command: the seeds per row that a t-test
    would need to tell the two CoTs apart (analysis.compute.stats.separation_table)."""
    if sep.empty:
        return ""
    from analysis.compute.stats import ALPHA, MAX_SEEDS, POWER

    out = [f"### Seeds needed to tell two rows' CoT apart (two-sided t-test at {ALPHA:.0%}, power {POWER:.0%}, "
           "from the spread of the seeds' mean CoT; the difference in parentheses)\n"]
    commands = [c for c in (command_label(p) for p in PAPER_COMMANDS) if c in set(sep["command"])]
    commands += sorted(set(sep["command"]) - set(commands))
    out += md.head(["constraints", "actions", "rows", *commands])
    labels = dict(GAITS)
    for (mode, action, a, b), g in sep.groupby(["mode", "action", "gait_a", "gait_b"], sort=False):
        by_cmd = {r.command: r for r in g.itertuples()}
        texts = []
        for c in commands:
            r = by_cmd.get(c)
            if r is None or not _num(r.seeds_needed):
                texts.append("-" if r is None else f"n/a ({r.cot_diff:+.2f})")
                continue
            n = int(r.seeds_needed)
            texts.append((f">{MAX_SEEDS}" if n > MAX_SEEDS else str(n)) + f" ({r.cot_diff:+.2f})")
        out.append(md.row([mode, ACTIONS.get(action, action), f"{labels.get(a, a)} - {labels.get(b, b)}", *texts]))
    return "\n".join(out) + "\n"
