"""What runs simulations to answer a question about the method, beside the pipeline: the learning-quality
studies (rows of overrides trained, selected, evaluated and tabulated) and the check of checkpoint
selection against full-length re-scoring. They read and write run directories through gait_sweep and
tabulate through analysis; analysis itself never simulates."""

from __future__ import annotations

from pathlib import Path

import pandas as pd


def show_and_keep(table: pd.DataFrame, shown: pd.DataFrame, out: Path | None, stem: str) -> str:
    """Print a probe's table (`shown`, rounded for reading) as Markdown and, with `out`, keep it as
    out/<stem>.md beside the unrounded out/<stem>.csv; returns the Markdown."""
    from analysis.render import markdown as md

    text = "\n".join(md.table(list(shown.columns), shown.itertuples(index=False)))
    print(text)
    if out:
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(out / f"{stem}.csv", index=False)
        (out / f"{stem}.md").write_text(text + "\n")
    return text


def sidecars_of(roots: list[Path]) -> list[Path]:
    """Every exported policy's policy.json under the given folders or files, in order; a root with none
    is a ConfigError naming it."""
    from gait_sweep.config import ConfigError
    from gait_sweep.policy.export import exported_policies

    out = []
    for root in roots:
        found = exported_policies(root)
        if not found:
            raise ConfigError(f"{root}: no exported policy (a policy.json, its folder, or a folder of them)")
        out += found
    return out
