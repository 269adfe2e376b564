"""Name the gait a policy runs from its footfalls, by Hildebrand's scheme.

Hildebrand describes a gait by its duty factor (the fraction of a stride each foot is on the ground)
and by each foot's phase: when it touches down, as a fraction of the stride, behind a reference foot
(here the left hind, as he used). Symmetrical gaits have the two feet of each pair half a stride
apart; asymmetrical ones do not. From the phases (LH = 0):

two beats
    trot: both diagonal pairs together; pace: both lateral pairs together; bound: the hind pair
    together and the fore pair together; pronk: all four feet together.
three beats
    half bound: one of the hind and fore pairs together, the other apart; canter: one diagonal pair
    together, the other two feet apart. (One lateral pair together is outside the scheme: `unnamed`.)
four beats
    walk: symmetrical, each pair's feet half a stride apart; gallop otherwise: transverse when the
    first foot down of each pair is on the same side (LH RH LF RF), rotary when the sides alternate
    (LH RH RF LF, around the body).

Feet "together" land within SYNC of a stride of each other. A history whose feet do not keep one
stride (a foot with a very different touchdown count) or whose phases scatter is `irregular`; one in
which no foot lifts is `stand`. A footfall is a touchdown that ends a real swing: a short lift-off
within stance (a stutter) is not a step. The first TRANSIENT_S, the start from a standstill, is left out.

Hildebrand, M. (1965). Symmetrical gaits of horses. Science 150, 701-708.
Hildebrand, M. (1977). Analysis of asymmetrical gaits. Journal of Mammalogy 58, 131-156.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from gait_sweep.config import LEGS

REFERENCE = "LH"  # Hildebrand's reference foot
SYNC = 0.125  # of a stride: half the spacing of a four-beat gait's footfalls
MIN_REGULARITY = 0.6  # phase concentration (mean resultant length) below which a foot has no steady phase
TRANSIENT_S = 1.0  # the start from a standstill, left out
STUTTER = 0.5  # a lift-off shorter than this fraction of the leg's long swings is not a step
GAIT_NAMES = ("walk", "trot", "pace", "pronk", "bound", "half_bound", "canter", "transverse_gallop",
              "rotary_gallop", "unnamed", "stand", "irregular")


@dataclass(frozen=True)
class Footfall:
    """What a contact history's footfalls say, and the gait they name."""

    gait: str  # one of GAIT_NAMES
    duty_factor: float  # the mean over the legs of the fraction of time in contact (whole strides)
    stride_s: float | None  # the median time between the reference foot's touchdowns
    phase: dict[str, float | None]  # each leg's touchdown lag behind the reference foot, fraction of a stride
    regularity: float  # the smallest phase concentration over the legs (1 = every stride alike)
    sample_s: float | None = None  # the contact history's sampling interval: a phase is known to about this

    def as_dict(self) -> dict:
        return asdict(self)


def _circular(phases: np.ndarray) -> tuple[float, float]:
    """Circular mean (in [0, 1)) and mean resultant length of phases given as fractions of a cycle."""
    z = np.exp(2j * np.pi * phases).mean()
    return float(np.mod(np.angle(z) / (2 * np.pi), 1.0)), float(np.abs(z))


def _apart(a: float, b: float) -> float:
    """Distance between two phases on the cycle (fractions of a stride, at most 1/2)."""
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def name_gait(phase: dict[str, float]) -> str:
    """Hildebrand's name for the phases (each leg's lag behind LH, fractions of a stride)."""
    lf, rf, lh, rh = (phase[leg] for leg in ("LF", "RF", "LH", "RH"))

    def together(a: float, b: float) -> bool:
        return _apart(a, b) < SYNC

    hind, fore = together(lh, rh), together(lf, rf)
    diagonal, lateral = together(lf, rh) + together(rf, lh), together(lf, lh) + together(rf, rh)
    if hind and fore and diagonal == 2:
        return "pronk"
    # two beats: both pairs of one kind together (their beats need not be evenly spaced)
    if diagonal == 2:
        return "trot"
    if lateral == 2:
        return "pace"
    if hind and fore:
        return "bound"
    if hind or fore:
        return "half_bound"
    if diagonal == 1:
        return "canter"
    if lateral == 1:
        return "unnamed"  # three beats around a lateral pair: outside the scheme
    if together(rh, lh + 0.5) and together(rf, lf + 0.5):
        return "walk"  # four evenly paired beats: each pair half a stride apart
    # four beats: which foot of each pair lands first (the other follows within half a stride)
    first_hind = "L" if (rh - lh) % 1.0 < 0.5 else "R"
    first_fore = "L" if (rf - lf) % 1.0 < 0.5 else "R"
    return "transverse_gallop" if first_hind == first_fore else "rotary_gallop"


def footfalls(contact: np.ndarray) -> np.ndarray:
    """Indices of one leg's footfalls in its (T,) bool contact history: the touchdowns that end a real
    swing. A touchdown after a lift-off shorter than STUTTER of the leg's long swings (its 90th
    percentile) is a stutter within stance, not a step."""
    edges = np.flatnonzero(np.diff(contact.astype(np.int8))) + 1  # where the value changes
    lift = edges[~contact[edges]]
    down = edges[contact[edges]]
    if len(lift) == 0 or len(down) == 0:
        return np.zeros(0, dtype=np.int64)
    down = down[down > lift[0]]  # a touchdown ends the swing that the last lift-off before it began
    swing = down - lift[np.searchsorted(lift, down) - 1]
    return down[swing >= STUTTER * np.percentile(swing, 90)] if len(swing) else down


def classify(contacts: np.ndarray, dt: float, transient_s: float = TRANSIENT_S) -> Footfall:
    """Classify a (T, 4) bool contact history over LEGS (LF RF LH RH) sampled every dt seconds. Sampled
    at the policy step, a phase is known to a step (0.067 of a 0.3 s stride, against SYNC's 0.125); at
    the physics step, to a millisecond or so."""
    return replace(_classify(contacts, dt, transient_s), sample_s=dt)


def _classify(contacts: np.ndarray, dt: float, transient_s: float) -> Footfall:
    c = np.asarray(contacts, dtype=bool)[int(round(transient_s / dt)):]
    duty = float(c.mean()) if c.size else 0.0
    no_phase = {leg: None for leg in LEGS}  # no steady phase (None: JSON null in eval.json)
    if len(c) < 2:
        return Footfall("irregular", duty, None, no_phase, 0.0)
    steps = [footfalls(c[:, k]) for k in range(len(LEGS))]
    if not any(len(s) for s in steps):
        return Footfall("stand" if duty > 0.5 else "irregular", duty, None, no_phase, 0.0)
    ref = steps[LEGS.index(REFERENCE)]
    if len(ref) < 3 or min(len(s) for s in steps) < 2:
        return Footfall("irregular", duty, None, no_phase, 0.0)
    period = np.diff(ref)
    stride = float(np.median(period) * dt)
    duty = float(c[ref[0]:ref[-1]].mean())  # over whole strides
    phase, regularity = {}, 1.0
    for leg, s in zip(LEGS, steps):
        # the touchdowns inside a complete reference stride, each as a fraction of that stride
        s = s[(s >= ref[0]) & (s < ref[-1])]
        if len(s) == 0 or not 0.7 <= len(s) / len(period) <= 1.4:  # one touchdown per stride, give or take
            return Footfall("irregular", duty, stride, no_phase, 0.0)
        k = np.searchsorted(ref, s, side="right") - 1
        mean, concentration = _circular((s - ref[k]) / period[k])
        phase[leg] = 0.0 if leg == REFERENCE else round(mean, 4)
        regularity = min(regularity, concentration)
    gait = name_gait(phase) if regularity >= MIN_REGULARITY else "irregular"
    return Footfall(gait, duty, stride, phase, round(regularity, 4))
