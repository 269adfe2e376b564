"""Cost of Transport by action space, the records: one cell per job and command (its outcome, speed
and CoT under every energy definition), ordered and grouped by (sweep, gait, action space, budget,
command), so that a group never mixes two amounts of learning or two study rows."""

from __future__ import annotations

from dataclasses import dataclass

from analysis.load.paper import ACTIONS, GAITS
from analysis.load.sweep import Job


@dataclass(frozen=True)
class Cell:
    """One job's evaluation at one command."""

    source: str  # the sweep (or run) directory it was found under, as given
    mode: str  # constraints: soft, hard
    gait: str
    action: str  # control.mode
    samples: int  # training budget: envs x steps per env x iterations
    seed: int
    vx: float
    ran_full: bool
    abort_reason: str  # "" when it ran the full duration
    abort_at_s: float | None  # the earliest abort's time
    speed: float  # mean forward speed, m/s
    cot: dict[str, float | None]  # per energy definition

    @property
    def group(self) -> tuple[str, str, str, int]:
        return self.source, self.gait, self.action, self.samples


@dataclass(frozen=True)
class Group:
    """The seeds of one (sweep, gait, action space, budget) at one command."""

    source: str
    gait: str
    action: str
    samples: int
    vx: float
    cells: tuple[Cell, ...]

    @property
    def ran(self) -> list[Cell]:
        return [c for c in self.cells if c.ran_full]


def job_cells(job: Job, source: str) -> list[Cell]:
    if job.eval is None:
        return []
    out = []
    for c in job.eval.commands:
        reason = "" if c.ran_full else (c.abort_reasons[0] if c.abort_reasons else "abort")
        at = None if c.ran_full else (min(c.abort_times_s) if c.abort_times_s else 0.0)
        out.append(Cell(source=source, mode=job.mode, gait=job.gait, action=job.action, samples=job.samples,
                        seed=job.seed, vx=c.vx, ran_full=c.ran_full, abort_reason=reason, abort_at_s=at,
                        speed=c.mean_forward_speed, cot=dict(c.cot)))
    return out


def ordered(cells: list[Cell]) -> list[Cell]:
    """The tables' order: gait row, budget, action space, sweep, seed, command."""
    rank = {g: i for i, (g, _) in enumerate(GAITS)}
    actions = list(ACTIONS)
    return sorted(cells, key=lambda c: (rank.get(c.gait, 99), c.samples,
                                        actions.index(c.action) if c.action in actions else 9, c.source,
                                        c.seed, c.vx))


def groups(cells: list[Cell]) -> list[Group]:
    by_key: dict[tuple, list[Cell]] = {}
    for c in ordered(cells):
        by_key.setdefault((c.group, c.vx), []).append(c)
    return [Group(*key, vx, tuple(members)) for (key, vx), members in by_key.items()]
