"""The quality targets' checks (analysis.compute.targets) as a Markdown table.
"""

from __future__ import annotations

from analysis.compute.targets import Check
from analysis.load.paper import ACTIONS
from analysis.render import markdown as md


def render_markdown(checks: list[Check]) -> str:
    if not checks:
        return ""
    met = {True: "yes", False: "**no**", None: "n/a"}
    lines = ["### Quality targets (every seed counted; analysis/compute/targets.py)\n",
             *md.table(["constraints", "actions", "target", "required", "measured", "met", "shortfall"],
                       [(c.setting.mode, ACTIONS.get(c.setting.action, c.setting.action), c.name, c.required,
                         c.measured, met[c.passed], c.shortfall) for c in checks])]
    return "\n".join(lines) + "\n"
