"""The footfall classifier (Hildebrand's scheme) on hand-made contact histories."""

from __future__ import annotations

import numpy as np
import pytest

from gait_sweep.config import CONF_DIR, LEGS, load_gait
from gait_sweep.mdp.footfall import classify, name_gait

DT = 0.02


def history(phase: dict[str, float], duty: float, period: float = 20.0, steps: int = 500,
            jitter: float = 0.0, seed: int = 0) -> np.ndarray:
    """(steps, 4) contacts: leg k down while (t / period - phase_k) mod 1 < duty; `jitter` moves each
    touchdown by up to that many steps at random."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps, dtype=float)
    out = np.zeros((steps, len(LEGS)), dtype=bool)
    for k, leg in enumerate(LEGS):
        shift = rng.uniform(-jitter, jitter, size=steps // int(period) + 2)
        cycle = np.floor(t / period - phase[leg])
        local = t / period - phase[leg] - cycle + shift[cycle.astype(int) % len(shift)] / period
        out[:, k] = (local >= -1e-9) & (local < duty - 1e-9)
    return out


def from_sequence(sequence: list[list[str]], state_steps: int = 6, steps: int = 500) -> np.ndarray:
    """The contacts of a gait file's sequence, each state held for state_steps policy steps."""
    k = len(sequence)
    rows = [[leg in sequence[(t // state_steps) % k] for leg in LEGS] for t in range(steps)]
    return np.array(rows, dtype=bool)


HAND_MADE = {
    # gait: (phases behind LH, duty factor)
    "walk": ({"LH": 0, "LF": 0.25, "RH": 0.5, "RF": 0.75}, 0.7),  # a lateral-sequence walk
    "trot": ({"LH": 0, "RF": 0, "LF": 0.5, "RH": 0.5}, 0.4),
    "pace": ({"LH": 0, "LF": 0, "RH": 0.5, "RF": 0.5}, 0.45),
    "pronk": ({"LH": 0, "LF": 0, "RH": 0, "RF": 0}, 0.3),
    "bound": ({"LH": 0, "RH": 0.03, "LF": 0.5, "RF": 0.52}, 0.3),
    "half_bound": ({"LH": 0, "RH": 0, "RF": 0.35, "LF": 0.55}, 0.3),
    "canter": ({"RH": 0.67, "LH": 0, "RF": 0, "LF": 0.33}, 0.35),
    "transverse_gallop": ({"LH": 0, "RH": 0.15, "LF": 0.5, "RF": 0.65}, 0.3),
    "rotary_gallop": ({"LH": 0, "RH": 0.15, "RF": 0.5, "LF": 0.65}, 0.3),
}


@pytest.mark.parametrize("gait", sorted(HAND_MADE))
def test_each_gait_of_the_scheme_is_named(gait):
    phase, duty = HAND_MADE[gait]
    got = classify(history(phase, duty), DT)
    assert got.gait == gait, got
    assert abs(got.duty_factor - duty) < 0.03 and got.stride_s == pytest.approx(20 * DT)
    assert got.regularity > 0.99
    for leg in LEGS:
        assert min(abs(got.phase[leg] - phase[leg]) % 1.0, 1 - abs(got.phase[leg] - phase[leg]) % 1.0) < 0.05  # a step is 0.05


@pytest.mark.parametrize("gait", ["trot", "pace", "canter", "rotary_gallop"])
def test_a_stride_of_11_steps_with_a_step_of_jitter_keeps_its_name(gait):
    """A policy's pace stride is about 0.22 s, 11 steps at 50 Hz, and its touchdowns wander."""
    phase, duty = HAND_MADE[gait]
    assert classify(history(phase, duty, period=11.3, jitter=1.0, seed=4), DT).gait == gait


@pytest.mark.parametrize("name", ["canter", "half_bound", "pace", "rotary_gallop", "trot"])
def test_the_grid_gaits_contact_sequences_are_named_after_their_files(name):
    sequence = load_gait(CONF_DIR / "gait" / f"{name}.yaml").sequence
    assert classify(from_sequence(sequence), DT).gait == name


def test_standing_scattered_and_too_short_histories():
    assert classify(np.ones((300, 4), dtype=bool), DT).gait == "stand"
    rng = np.random.default_rng(0)
    noisy = classify(rng.random((500, 4)) < 0.5, DT)
    assert noisy.gait == "irregular" and noisy.regularity < 0.6
    import json

    json.dumps(classify(np.ones((300, 4), dtype=bool), DT).as_dict(), allow_nan=False)  # no phase: null, not NaN
    assert classify(np.ones((10, 4), dtype=bool), DT).gait == "irregular"  # all of it transient
    # one foot steps twice per stride of the others: no common stride
    trot = history(HAND_MADE["trot"][0], 0.4)
    trot[:, 0] = history(HAND_MADE["trot"][0], 0.4, period=10.0)[:, 0]
    assert classify(trot, DT).gait == "irregular"


def test_the_transient_is_left_out():
    """A second of standing before a trot does not change the name."""
    trot = history(HAND_MADE["trot"][0], 0.4)
    trot[:50] = True
    assert classify(trot, DT).gait == "trot"
    assert classify(trot, DT, transient_s=0.0).gait == "trot"


def test_name_gait_sides_of_a_gallop():
    # the paper's rotary gallop RH, LH, LF, RF: the first hind down is RH, the first fore LF
    assert name_gait({"LH": 0.0, "RH": 0.75, "LF": 0.25, "RF": 0.5}) == "rotary_gallop"
    assert name_gait({"LH": 0.0, "RH": 0.75, "RF": 0.25, "LF": 0.5}) == "transverse_gallop"


def test_unevenly_spaced_pairs_keep_their_two_beat_name():
    """A trot whose second diagonal lands at 0.6 of the stride is still a trot; a lone lateral pair is
    outside the scheme."""
    assert name_gait({"LH": 0.0, "RF": 0.02, "LF": 0.58, "RH": 0.66}) == "trot"
    assert name_gait({"LH": 0.0, "LF": 0.03, "RF": 0.4, "RH": 0.7}) == "unnamed"


def test_touchdowns_at_the_physics_step_name_a_pace_that_the_policy_step_cannot():
    """A 0.3 s pace whose lateral pairs land 33 ms (0.11 of a stride) apart: together by SYNC's 0.125.
    Sampled every 20 ms policy step, a touchdown's time is rounded up to the step's end, so one pair
    reads 40 ms apart and the name is lost; sampled every 1 ms physics step, both pairs read 0.11."""
    phase = {"LH": 0.0, "LF": 0.11, "RH": 0.5, "RF": 0.61}
    physics = history(phase, 0.45, period=300.0, steps=10_000)  # 1 ms samples
    policy = physics[19::20]  # the contacts at each 20 ms step's last physics step
    fine, coarse = classify(physics, 0.001), classify(policy, DT)
    assert fine.gait == "pace" and fine.sample_s == 0.001 and coarse.sample_s == DT
    assert all(abs(fine.phase[leg] - phase[leg]) < 0.005 for leg in LEGS)
    assert coarse.gait != "pace" and abs(coarse.phase["RF"] - coarse.phase["RH"] - 0.11) > 0.02
