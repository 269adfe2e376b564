"""Gait changes within an episode: a policy run through a pinned schedule of (time, gait, command).

    gait-sweep schedule SOURCE "0:trot:1, 5:pace:2, 10:trot:1" [--duration S] [--episodes N] [--out FILE]

SOURCE is a run directory (its chosen checkpoint) or an exported policy. Each entry of the schedule is
START_S:GAIT:VX, or START_S:GAIT:VX-VX2 for a forward command ramped linearly from VX to VX2 until the next
entry (or the end). At each entry the env switches to its gait (the tracker restarts at the gait's first
contact set) and its command. Episodes run at the evaluation's physics step under its abort set, the
first from the standstill, the others perturbed (eval.num_envs, eval.standstill_first).

Per gait change it measures:
- success: the episode ran to the end of the new gait's segment and completed one full cycle of the new
  gait's contact sequence within it;
- duration: from the switch to the end of that first full cycle, in seconds and in the new gait's
  strides (its median cycle time over the rest of the segment);
- speed dip: the lower of the two commands minus the slowest 0.5 s mean forward speed within 2 s of the
  switch (m/s, 0 when it never fell below);
and over the whole run the Cost of Transport (eq. 21-23), per segment the speed, the gait match and the
gait the footfall classifier names after the first cycle. The result goes to FILE (default
schedule_<entries>.json beside the policy) and prints as a table.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from gait_sweep.config import Config, ConfigError
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, cost_of_transport
from gait_sweep.mdp.footfall import classify
from gait_sweep.run.outcome import OutcomeError
from gait_sweep.run.train import CheckpointError

DIP_WINDOW_S = 0.5  # the speed averaged over this long when looking for the dip
DIP_HORIZON_S = 2.0  # the dip is looked for this long after a switch
WINDOW_S = 1.0  # the run's speed, CoT and named gait along it, per window of this length
_ENTRY = re.compile(r"\s*([0-9.]+)\s*:\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*([0-9.]+)(?:\s*-\s*([0-9.]+))?\s*")


@dataclass(frozen=True)
class Entry:
    start_s: float
    gait: str
    vx: float
    vx_end: float | None = None  # a ramp to this speed at the next entry's start (or the end)


@dataclass(frozen=True)
class Schedule:
    entries: tuple[Entry, ...]
    duration_s: float

    @classmethod
    def parse(cls, text: str, duration_s: float | None = None) -> Schedule:
        """'0:trot:1, 5:pace:2-3' (module docstring); a ConfigError names the entry."""
        entries = []
        for i, item in enumerate(text.split(",")):
            m = _ENTRY.fullmatch(item)
            if not m:
                raise ConfigError(f"schedule entry {i + 1} {item.strip()!r}: expected START_S:GAIT:VX or "
                                  "START_S:GAIT:VX-VX2 (seconds, a gait name, m/s)")
            try:
                start, vx = float(m[1]), float(m[3])
                end = float(m[4]) if m[4] else None
            except ValueError:
                raise ConfigError(f"schedule entry {i + 1} {item.strip()!r}: not a number") from None
            entries.append(Entry(start, m[2], vx, end))
        if entries[0].start_s != 0.0:
            raise ConfigError(f"schedule entry 1: starts at {entries[0].start_s:g} s; the first entry starts at 0")
        for i in range(1, len(entries)):
            if entries[i].start_s <= entries[i - 1].start_s:
                raise ConfigError(f"schedule entry {i + 1}: starts at {entries[i].start_s:g} s, not after entry {i}")
        last = entries[-1].start_s
        duration = duration_s if duration_s is not None else last + 5.0
        if duration <= last:
            raise ConfigError(f"--duration {duration:g}: the last entry starts at {last:g} s")
        return cls(tuple(entries), float(duration))

    def ends(self) -> list[float]:
        return [e.start_s for e in self.entries[1:]] + [self.duration_s]

    def commands(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Per policy step: the entry index (T,) and the forward command (T,)."""
        t = np.arange(int(round(self.duration_s / dt))) * dt
        starts = np.array([e.start_s for e in self.entries])
        idx = np.searchsorted(starts, t + 1e-9, side="right") - 1
        vx = np.empty(len(t))
        for k, (e, end) in enumerate(zip(self.entries, self.ends())):
            at = idx == k
            top = e.vx if e.vx_end is None else e.vx_end
            vx[at] = e.vx + (top - e.vx) * (t[at] - e.start_s) / (end - e.start_s)
        return idx, vx


@dataclass
class Transition:
    at_s: float
    from_gait: str
    to_gait: str
    episodes: int
    success: int  # episodes that ran the new segment to its end and completed one full cycle of the new gait
    duration_s: float | None  # mean over the successful episodes
    duration_strides: float | None
    speed_dip_mps: float  # mean over the episodes alive at the switch


@dataclass
class SegmentResult:
    start_s: float
    end_s: float
    gait: str
    command: list[float]  # forward command at the start and the end of the segment
    alive: int  # episodes alive at its end
    mean_forward_speed: float | None
    gait_match: float | None
    named: dict[str, int]  # what the footfall classifier names after the first cycle, by episodes


@dataclass
class Window:
    """WINDOW_S of the run: per episode (None where it had stopped) its speed, CoT and named gait."""

    start_s: float
    end_s: float
    gait: str  # the schedule's gait at the window's start
    command: float  # mean forward command
    speed: list[float | None]
    cot: list[float | None]  # the window's energy over m g times its displacement (energy definition: cot_energy)
    named: list[str | None]


@dataclass
class ScheduleResult:
    source: str
    schedule: str
    duration_s: float
    physics_timestep: float
    episodes: int
    survived: int
    time_s: list[float]  # per episode, how long it ran
    distance_m: list[float]
    cot: dict[str, list[float | None]]  # per energy definition, per episode: the whole run's CoT
    segments: list[SegmentResult] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)
    cot_energy: str = "signed"
    windows: list[Window] = field(default_factory=list)


def first_cycle(advances: np.ndarray, length: int) -> int | None:
    """The step (index into advances, counted from the switch) at which a tracker restarted at the
    switch has passed through all `length` contact sets of its gait once; None if it never did."""
    done = np.flatnonzero(advances >= length)
    return int(done[0]) if len(done) else None


def cycle_period(advances: np.ndarray, length: int, dt: float) -> float | None:
    """The median time between successive full cycles of the contact sequence (advances counted from
    the switch); None with fewer than two cycles after the first."""
    cycles = advances // length
    ends = np.flatnonzero(np.diff(cycles) > 0) + 1
    if len(ends) < 3:
        return None
    return float(np.median(np.diff(ends)) * dt)


def speed_dip(vx: np.ndarray, floor_cmd: float, dt: float) -> float:
    """floor_cmd minus the slowest DIP_WINDOW_S mean of vx (the speeds after a switch, over
    DIP_HORIZON_S), 0 when it never fell below."""
    n = max(1, int(round(DIP_WINDOW_S / dt)))
    v = vx[: int(round(DIP_HORIZON_S / dt))]
    if len(v) < n:
        return 0.0
    means = np.convolve(v, np.ones(n) / n, mode="valid")
    return float(max(0.0, floor_cmd - means.min()))


class _Trace:
    """Every step of every episode (a GaitEnv step hook), with the gait tracker's advance count."""

    def __init__(self, env, steps: int):
        n = env.num_envs
        self.env = env
        self.vx = np.full((steps, n), np.nan)
        self.alive = np.zeros((steps, n), dtype=bool)
        # every physics step's foot contacts, which the footfalls are named from (as the evaluation does)
        self.contact = np.zeros((steps, n, env.cfg.env.decimation, 4), dtype=bool)
        self.physics_dt = env.dt / env.cfg.env.decimation
        self.advances = np.zeros((steps, n), dtype=np.int64)
        self.match = np.zeros((steps, n), dtype=bool)
        self.energy = np.zeros((n, len(ENERGY_DEFINITIONS)))
        self.energy_t = np.full((steps, n, len(ENERGY_DEFINITIONS)), np.nan)  # since the start, after each step
        self.xy_t = np.full((steps, n, 2), np.nan)
        self.start_xy = np.array(env.host(env.qpos[:, :2]))
        self.end_xy = self.start_xy.copy()
        self.running = np.ones(n, dtype=bool)
        self.t = 0

    @property
    def alive_after(self) -> np.ndarray:
        """(T, N): the episode was still running after step t."""
        return np.vstack([self.alive[1:], self.running[None]])

    def named(self, s0: int, s1: int, i: int) -> str:
        """The gait env i's footfalls name over policy steps s0..s1-1, from their physics steps."""
        return classify(self.contact[s0:s1, i].reshape(-1, 4), self.physics_dt, transient_s=0.0).gait

    def on_step(self, rec) -> None:
        a = self.running
        self.alive[self.t] = a
        self.vx[self.t, a] = rec.signals.base_lin_vel[a, 0]
        self.contact[self.t] = rec.physics.foot_contact
        self.advances[self.t] = self.env.host(self.env.gait.advances)
        self.match[self.t] = rec.gait_match
        self.energy[a] = rec.energy[a]
        self.end_xy[a] = rec.qpos[a, :2]
        self.energy_t[self.t, a] = rec.energy[a]
        self.xy_t[self.t, a] = rec.qpos[a, :2]
        self.running = a & ~rec.ended
        self.t += 1


def run_schedule(cfg: Config, checkpoint: Path, schedule: Schedule, source: str = "") -> ScheduleResult:
    """Run the policy through the schedule, eval.num_envs episodes at once (module docstring)."""
    from gait_sweep.run.evaluation import evaluation_env

    names = [m.name for m in cfg.gait.members] if cfg.gait.is_set else [cfg.gait.name]
    for i, e in enumerate(schedule.entries):
        if e.gait not in names:
            raise ConfigError(f"schedule entry {i + 1}: gait {e.gait!r} is not one this policy runs ({', '.join(names)})")
    per = cfg.eval.num_envs
    env, policy, cfg = evaluation_env(cfg, checkpoint, per, schedule.duration_s)
    entry_of, vx_cmd = schedule.commands(env.dt)
    member = [names.index(e.gait) for e in schedule.entries]
    lengths = [int(k) for k in env.gait.lengths]  # contact sets per member (0: no reference)
    command = np.zeros((per, 3))
    command[:, 0] = vx_cmd[0]
    env.set_commands(command)
    env.gait.pin(np.full(per, member[0]))
    if cfg.eval.standstill_first:
        env.start_noise[::per] = 0.0
    env.reset()
    trace = _Trace(env, len(vx_cmd))
    env.add_step_hook(trace.on_step)
    mass = float(np.sum(env.model.body_mass))
    obs = env.get_observations()
    with torch.inference_mode():
        for step in range(len(vx_cmd)):
            if not trace.running.any():
                break
            if step and entry_of[step] != entry_of[step - 1]:
                env.set_gaits(np.full(per, member[entry_of[step]]))
            command[:, 0] = vx_cmd[step]
            env.set_commands(command)
            obs = env.get_observations()
            obs, _, _, _ = env.step(policy(obs))
    env.close()
    return _result(schedule, trace, env.dt, mass, cfg, lengths, names, source)


def _result(schedule: Schedule, tr: _Trace, dt: float, mass: float, cfg: Config, lengths: list[int],
            names: list[str], source: str) -> ScheduleResult:
    n = tr.alive.shape[1]
    lived = tr.alive.sum(axis=0)
    distance = np.linalg.norm(tr.end_xy - tr.start_xy, axis=1)
    starts = [int(round(e.start_s / dt)) for e in schedule.entries]
    ends = starts[1:] + [len(tr.vx)]
    _, vx_cmd = schedule.commands(dt)
    segments = []
    for k, e in enumerate(schedule.entries):
        s0, s1 = starts[k], ends[k]
        length = lengths[names.index(e.gait)]
        alive_end = tr.alive_after[s1 - 1]
        speeds = tr.vx[s0:s1][tr.alive[s0:s1]]
        named: Counter = Counter()
        for i in np.flatnonzero(tr.alive[s0]):
            adv = tr.advances[s0:s1, i]
            first = first_cycle(adv, length) if length else 0
            ran = int(tr.alive[s0:s1, i].sum())
            if first is not None and ran - first > 1:
                named[tr.named(s0 + first, s0 + ran, i)] += 1
        segments.append(SegmentResult(
            start_s=e.start_s, end_s=s1 * dt, gait=e.gait, command=[float(vx_cmd[s0]), float(vx_cmd[s1 - 1])],
            alive=int(alive_end.sum()), mean_forward_speed=float(speeds.mean()) if speeds.size else None,
            gait_match=float(tr.match[s0:s1][tr.alive[s0:s1]].mean()) if length and speeds.size else None,
            named=dict(named.most_common())))
    transitions = [_transition(schedule, tr, dt, k, starts, ends, lengths[names.index(schedule.entries[k].gait)])
                   for k in range(1, len(schedule.entries))
                   if schedule.entries[k].gait != schedule.entries[k - 1].gait]
    cot = {d: [cost_of_transport(tr.energy[i, j], mass, float(distance[i]), min_distance=cfg.eval.min_distance_m)
               for i in range(n)] for j, d in enumerate(ENERGY_DEFINITIONS)}
    energy = cfg.eval.energy
    return ScheduleResult(source=source, schedule=", ".join(_entry_text(e) for e in schedule.entries),
                          cot_energy=energy, windows=windows(schedule, tr, dt, mass, energy),
                          duration_s=schedule.duration_s, physics_timestep=cfg.env.timestep, episodes=n,
                          survived=int(tr.running.sum()),
                          time_s=(lived * dt).round(4).tolist(), distance_m=distance.round(4).tolist(), cot=cot,
                          segments=segments, transitions=transitions)


def windows(schedule: Schedule, tr: _Trace, dt: float, mass: float, energy: str,
            window_s: float = WINDOW_S) -> list[Window]:
    """The run in windows of window_s: per episode alive through the window, its mean speed, its CoT
    (energy gained over m g times the displacement) and the gait its footfalls name."""
    from gait_sweep.mdp.energy import GRAVITY

    entry_of, vx_cmd = schedule.commands(dt)
    per, j = max(2, int(round(window_s / dt))), ENERGY_DEFINITIONS.index(energy)
    out = []
    for s0 in range(0, len(vx_cmd) - per + 1, per):
        s1 = s0 + per
        speed, cot, named = [], [], []
        for i in range(tr.alive.shape[1]):
            if not tr.alive_after[s1 - 1, i]:
                speed.append(None), cot.append(None), named.append(None)
                continue
            e0 = tr.energy_t[s0 - 1, i, j] if s0 else 0.0
            xy0 = tr.xy_t[s0 - 1, i] if s0 else tr.start_xy[i]
            d = float(np.linalg.norm(tr.xy_t[s1 - 1, i] - xy0))
            speed.append(float(np.mean(tr.vx[s0:s1, i])))
            cot.append(float((tr.energy_t[s1 - 1, i, j] - e0) / (mass * GRAVITY * d)) if d > 1e-3 else None)
            named.append(tr.named(s0, s1, i))
        out.append(Window(start_s=s0 * dt, end_s=s1 * dt, gait=schedule.entries[entry_of[s0]].gait,
                          command=float(np.mean(vx_cmd[s0:s1])), speed=speed, cot=cot, named=named))
    return out


def _transition(schedule: Schedule, tr: _Trace, dt: float, k: int, starts: list[int], ends: list[int],
                length: int) -> Transition:
    s0, s1 = starts[k], ends[k]
    before, after = schedule.entries[k - 1], schedule.entries[k]
    floor_cmd = min(before.vx_end if before.vx_end is not None else before.vx, after.vx)
    at_switch = np.flatnonzero(tr.alive[s0])
    ok, durations, strides, dips = 0, [], [], []
    for i in at_switch:
        dips.append(speed_dip(np.nan_to_num(tr.vx[s0:s1, i], nan=0.0), floor_cmd, dt))
        through = tr.alive_after[s1 - 1, i]
        first = first_cycle(tr.advances[s0:s1, i], length) if length else 0
        if not through or first is None:
            continue
        ok += 1
        durations.append((first + 1) * dt)
        period = cycle_period(tr.advances[s0:s1, i], length, dt) if length else None
        if period:
            strides.append((first + 1) * dt / period)
    return Transition(at_s=after.start_s, from_gait=before.gait, to_gait=after.gait, episodes=len(at_switch),
                      success=ok, duration_s=float(np.mean(durations)) if durations else None,
                      duration_strides=float(np.mean(strides)) if strides else None,
                      speed_dip_mps=float(np.mean(dips)) if dips else 0.0)


def _entry_text(e: Entry) -> str:
    return f"{e.start_s:g}:{e.gait}:{e.vx:g}" + (f"-{e.vx_end:g}" if e.vx_end is not None else "")


def print_schedule(r: ScheduleResult, energy: str) -> None:
    cots = [c for c, t in zip(r.cot[energy], r.time_s) if c is not None and t >= r.duration_s - 1e-6]
    print(f"{r.source}: {r.schedule} ({r.duration_s:g} s, {r.episodes} episodes, physics {r.physics_timestep:g} s)")
    print(f"ran to the end: {r.survived}/{r.episodes}; CoT ({energy}) over the run: "
          + (f"{np.mean(cots):.3f} (mean of the {len(cots)} that ran to the end)" if cots else "n/d"))
    print(f"{'segment':>14} {'gait':>14} {'command':>11} {'speed':>7} {'match':>6} {'alive':>6}  named after its first cycle")
    for s in r.segments:
        speed = f"{s.mean_forward_speed:7.3f}" if s.mean_forward_speed is not None else f"{'-':>7}"
        match = f"{s.gait_match:6.3f}" if s.gait_match is not None else f"{'-':>6}"
        named = ", ".join(f"{k} {v}" for k, v in s.named.items()) or "-"
        print(f"{s.start_s:6.2f}-{s.end_s:<6.2f} {s.gait:>14} {s.command[0]:4.2f}-{s.command[1]:<4.2f}  {speed} {match} "
              f"{s.alive:>3}/{r.episodes}  {named}")
    for t in r.transitions:
        dur = f"{t.duration_s:.2f} s" if t.duration_s is not None else "-"
        strides = f" ({t.duration_strides:.1f} strides)" if t.duration_strides is not None else ""
        print(f"at {t.at_s:g} s {t.from_gait} -> {t.to_gait}: {t.success}/{t.episodes} changed, in {dur}{strides}; "
              f"speed dip {t.speed_dip_mps:.2f} m/s")


def main(argv: list[str] | None = None) -> int:
    from gait_sweep.policy.export import policy_source

    ap = argparse.ArgumentParser(prog="gait-sweep schedule", description=__doc__.split("\n\n")[0])
    ap.add_argument("source", type=Path, help="a run directory or an exported policy (policy.json or its folder)")
    ap.add_argument("schedule", help="START_S:GAIT:VX[-VX2], comma-separated")
    ap.add_argument("--duration", type=float, default=None, help="s (default: the last entry's start + 5)")
    ap.add_argument("--episodes", type=int, default=None, help="default: the run's eval.num_envs")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        schedule = Schedule.parse(args.schedule, args.duration)
        name, cfg, checkpoint = policy_source(args.source)
        if args.episodes is not None:
            if args.episodes < 1:
                raise ConfigError(f"--episodes {args.episodes}: at least 1")
            cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, num_envs=args.episodes))
        result = run_schedule(cfg, checkpoint, schedule, source=name)
    except (ConfigError, CheckpointError, OutcomeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or Path(checkpoint).parent / f"schedule_{re.sub(r'[^A-Za-z0-9._-]+', '_', result.schedule)}.json"
    out.write_text(json.dumps(dataclasses.asdict(result), indent=2))
    print_schedule(result, cfg.eval.energy)
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
