"""What the paper reports and the names the tables give things, in one place: the gait rows (discovered
from conf/gait) and their labels, the constraint modes and action spaces as table titles, the paper's
evaluation commands, its Tables 2-3 and what it says its policy without a gait reference runs."""

from __future__ import annotations

from gait_sweep.config import EvalConfig, discover_gaits

# Table rows, discovered from conf/gait in the paper's order (by name, no reference last):
# (gait config name, its label)
GAITS = [(g.name, g.display_name) for g in discover_gaits()]
GAIT_LABELS = dict(GAITS)
NO_REFERENCE = "none"  # the row of Tables 2-3 trained without a contact sequence
MODES = {"soft": "Table 2 (soft constraints)", "hard": "Table 3 (hard constraints)"}


# The policy's action space (control.mode), and whether one policy ran every gait (a gait set,
# gait.gaits): tables of different action spaces, or of per-gait and one-for-all policies, never mix
ONE_POLICY = "one policy for all gaits"
ACTIONS = {"pd": "PD-target actions", "torque": "torque actions",
           "pd_set": f"PD-target actions, {ONE_POLICY}", "torque_set": f"torque actions, {ONE_POLICY}"}


# Section 5's evaluation commands, the columns of Tables 2-3: the evaluation's own defaults (one home)
PAPER_COMMANDS = [tuple(c) for c in EvalConfig().commands]
# The paper's Tables 2 and 3 (CoT at {3,0,0}, {2,0,0}, {1,0,0}); its colours did not survive in the text
PAPER_COT = {
    "soft": {"canter": (1.35, 1.41, 1.55), "half_bound": (1.40, 1.48, 1.61), "pace": (1.42, 1.47, 1.57),
             "rotary_gallop": (1.42, 1.46, 1.57), "trot": (1.36, 1.36, 1.41), "none": (1.18, 1.24, 1.41)},
    "hard": {"canter": (1.49, 1.50, 1.55), "half_bound": (1.41, 1.47, 1.62), "pace": (1.61, 1.58, 1.63),
             "rotary_gallop": (1.48, 1.50, 1.65), "trot": (1.50, 1.49, 1.60), "none": (1.46, 1.47, 1.60)},
}

# Section 5 of the paper: without a gait reference its policy "defaults to a trot gait in the case of soft
# constraints or a canter gait in the case of hard constraints"
PAPER_NONE_GAIT = {"soft": "trot", "hard": "canter"}


def paper_cot(mode: str, gait: str, vx: float) -> float | None:
    """The paper's Table 2 (soft) or 3 (hard) CoT for this gait at forward command vx, if it has one."""
    row = PAPER_COT.get(mode, {}).get(gait)
    index = next((i for i, c in enumerate(PAPER_COMMANDS) if abs(c[0] - vx) < 1e-9), None)
    return row[index] if row is not None and index is not None else None
