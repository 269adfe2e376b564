"""An animation of a job's evaluation episode at one speed, rendered from its eval.mcap alone (no
simulation, so old runs get one too), as a small GIF for the report.

Two renderers:
- "mujoco": MuJoCo's offscreen renderer on the model the log's config describes, posed from the
  logged base pose and joint angles, camera tracking the base from the side. It needs an OpenGL
  backend (MUJOCO_GL=egl or osmesa), which MuJoCo fixes when it is imported, so it runs in a child
  process with MUJOCO_GL set (egl unless the user chose another);
- "matplotlib": a side view (x-z) drawn from the logged link frames (/tf) and foot positions, feet
  filled while in contact. It always works; the report uses it when the first fails.

    python -m analysis.animation RUN_DIR/eval.mcap OUT.gif [--speed 1] [--renderer mujoco|matplotlib]

A report animates all its jobs with one child process (`animate_all`), so MuJoCo's start-up is paid once.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gait_sweep.config import LEGS
from gait_sweep.mcap_log import McapContents, episode_at, read_mcap

CLIP_S = 2.0  # the episode's last 2 s (its steady gait: a few strides), or all of it if it ran less
FRAME_STEPS = 4  # every 4th policy step: 12.5 frames/s of a 50 Hz log, played in real time
WIDTH, HEIGHT = 320, 240
RENDERERS = ("mujoco", "matplotlib")
SKY = (236, 241, 248)


@dataclass(frozen=True)
class Clip:
    """What an animation shows, read from a log: F frames of one env's episode."""

    label: str
    time_s: np.ndarray  # (F,)
    qpos: np.ndarray  # (F, 19): base position, quaternion (w, x, y, z), 12 joint angles
    links: dict[str, np.ndarray]  # body name -> (F, 3) world position, from /tf
    feet: np.ndarray  # (F, 4, 3) world foot centres
    contact: np.ndarray  # (F, 4) bool
    config_json: str
    frame_s: float  # seconds of episode per frame


def read_clip(mcap: Path | McapContents, speed: float = 1.0, clip_s: float = CLIP_S, gait: str | None = None) -> Clip:
    """The clip of a log (a path, or one already read): the last `clip_s` of its episode at `speed`
    (in a gait set's log, of the env on member `gait`)."""
    log = mcap if isinstance(mcap, McapContents) else read_mcap(mcap)
    found = episode_at(log, speed, gait)
    if found is None:
        raise ValueError(f"{log.path}: no logged episode at {speed:g} m/s" + (f" on {gait}" if gait else ""))
    env, start, steps = found
    times = [t for t, _ in log.messages[f"/env{env}/step"]][: len(steps)]
    keep = [k for k in range(len(steps)) if steps[k]["time"] >= steps[-1]["time"] - clip_s][::FRAME_STEPS]
    if not keep:
        raise ValueError(f"{log.path}: the episode at {speed:g} m/s has no steps")
    prefix = f"env{env}/"
    wanted = {times[k] for k in keep}
    frames: dict[int, dict[str, list[float]]] = {}
    for t, m in log.messages.get("/tf", []):
        if t in wanted and m["child_frame_id"].startswith(prefix):
            p = m["translation"]
            frames.setdefault(t, {})[m["child_frame_id"][len(prefix):]] = [p["x"], p["y"], p["z"]]
    bodies = sorted(set.intersection(*(set(frames.get(times[k], {})) for k in keep)))
    sel = [steps[k] for k in keep]
    qpos = np.array([s["base"]["position"] + [s["base"]["orientation"][c] for c in "wxyz"] + s["joints"]["position"]
                     for s in sel])
    return Clip(label=str(start.get("label", f"env{env}")), time_s=np.array([s["time"] for s in sel]), qpos=qpos,
                links={b: np.array([frames[times[k]][b] for k in keep]) for b in bodies},
                feet=np.array([s["feet"]["position"] for s in sel]),
                contact=np.array([s["feet"]["contact"] for s in sel], dtype=bool),
                config_json=log.metadata.get("gait_sweep.config", {}).get("json", "{}"),
                frame_s=FRAME_STEPS * float(start["policy_dt"]))


def write_gif(frames: list[np.ndarray], path: Path, frame_s: float) -> None:
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=32, method=Image.Quantize.MEDIANCUT) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 * frame_s),
                   loop=0, optimize=True)
    tmp.replace(path)


def render_matplotlib(clip: Clip) -> list[np.ndarray]:
    """Side view from the logged link frames: per leg hip -> thigh -> shank -> foot, left legs dark,
    right legs light, a filled foot while it is in contact; the view follows the base."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(WIDTH / 80, HEIGHT / 80), dpi=80)
    out = []
    for f in range(len(clip.time_s)):
        ax.clear()
        x0 = clip.qpos[f, 0]
        ax.axhline(0.0, color="0.4", lw=1.5)
        for k, leg in enumerate(LEGS):
            chain = [clip.links[f"{leg}_{part}"][f] for part in ("HIP", "THIGH", "SHANK") if f"{leg}_{part}" in clip.links]
            pts = np.array(chain + [clip.feet[f, k]])
            colour = "#1f3b73" if leg.startswith("L") else "#7fa6e0"
            ax.plot(pts[:, 0], pts[:, 2], "-", color=colour, lw=2.5, solid_capstyle="round")
            ax.plot(*clip.feet[f, k, [0, 2]], "o", ms=6, color=colour, mfc=colour if clip.contact[f, k] else "white")
        hips = np.array([clip.links[f"{leg}_HIP"][f] for leg in LEGS if f"{leg}_HIP" in clip.links])
        if len(hips):
            ax.plot(hips[:, 0], hips[:, 2], "-", color="0.25", lw=6, solid_capstyle="round")
        ax.set_xlim(x0 - 0.9, x0 + 0.9)
        ax.set_ylim(-0.05, 0.9)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"{clip.label}  t = {clip.time_s[f]:.2f} s", fontsize=8)
        fig.tight_layout(pad=0.3)
        fig.canvas.draw()
        out.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())
    plt.close(fig)
    return out


def render_mujoco(clip: Clip) -> list[np.ndarray]:
    """MuJoCo's renderer on the logged config's model, posed frame by frame (kinematics only)."""
    import mujoco
    from omegaconf import OmegaConf

    from gait_sweep.config import Config, validate
    from gait_sweep.robot import build_model

    cfg = validate(OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.create(json.loads(clip.config_json))))
    m = build_model(cfg.robot, cfg.control, cfg.env)
    # the model has no lights and a grey floor: a bright headlight, a light floor and sky for a GIF
    m.vis.headlight.ambient[:] = 0.45
    m.vis.headlight.diffuse[:] = 0.6
    m.geom_rgba[m.geom_bodyid == 0] = (0.86, 0.86, 0.84, 1.0)
    m.geom_rgba[m.geom_bodyid != 0] = (0.45, 0.5, 0.6, 1.0)
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()  # a free camera beside the base, following it (a side view, like the fallback's)
    cam.distance, cam.azimuth, cam.elevation = 2.2, 90.0, -12.0
    out = []
    with mujoco.Renderer(m, HEIGHT, WIDTH) as renderer:
        for f in range(len(clip.time_s)):
            d.qpos[:] = clip.qpos[f]
            mujoco.mj_kinematics(m, d)
            cam.lookat[:] = (clip.qpos[f, 0], clip.qpos[f, 1], 0.35)
            renderer.update_scene(d, camera=cam)
            frame = renderer.render().copy()
            frame[frame.sum(axis=-1) == 0] = SKY  # no skybox in the model: the background is black
            frame[-3:, : round(WIDTH * (f + 1) / len(clip.time_s))] = (40, 90, 200)  # progress through the clip
            out.append(frame)
    return out


@dataclass(frozen=True)
class Animation:
    path: Path
    renderer: str  # one of RENDERERS
    frames: int
    seconds: float  # of the episode shown


def animate_all(items: list[tuple], speed: float = 1.0, renderer: str = "mujoco") -> dict[Path, Animation]:
    """Write an animation per (log, out.gif) or (log, out.gif, gait set member); returns out -> what was
    written. "mujoco" runs in one child process with an OpenGL backend; whatever it did not write (no GL,
    any failure) is drawn by matplotlib here. A log without an episode at `speed` is left out."""
    done: dict[Path, Animation] = {}
    items = [(it[0], it[1], it[2] if len(it) > 2 else None) for it in items]
    if renderer == "mujoco" and items:
        triples = [(log.path if isinstance(log, McapContents) else Path(log), out, gait or NO_GAIT)
                   for log, out, gait in items]
        env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
        args = [str(x) for triple in triples for x in triple]
        try:
            r = subprocess.run([sys.executable, "-m", "analysis.animation", "--child", "--speed", str(speed), *args],
                               env=env, capture_output=True, text=True, timeout=60 + 30 * len(items))
            for line in r.stdout.splitlines():
                if line.startswith("{"):
                    rec = json.loads(line)
                    out = Path(rec["out"])
                    done[out] = Animation(out, "mujoco", int(rec["frames"]), float(rec["seconds"]))
        except subprocess.TimeoutExpired:
            pass
    for log, out, gait in items:
        if Path(out) not in done:
            try:
                clip = read_clip(log, speed, gait=gait)
            except ValueError:
                continue
            write_gif(render_matplotlib(clip), Path(out), clip.frame_s)
            done[Path(out)] = Animation(Path(out), "matplotlib", len(clip.time_s), len(clip.time_s) * clip.frame_s)
    return done


NO_GAIT = "-"  # the child's placeholder for "the log's one gait"


def _child(triples: list[str], speed: float) -> None:
    """In a process whose MuJoCo has an OpenGL backend: render each (mcap, out, gait) triple, one JSON
    line each."""
    for mcap, out, gait in zip(triples[::3], triples[1::3], triples[2::3]):
        try:
            clip = read_clip(Path(mcap), speed, gait=None if gait == NO_GAIT else gait)
            write_gif(render_mujoco(clip), Path(out), clip.frame_s)
        except Exception as exc:  # noqa: BLE001 - the parent draws this one with matplotlib
            print(f"{mcap}: {type(exc).__name__}: {exc}", file=sys.stderr)
            continue
        print(json.dumps({"out": out, "frames": len(clip.time_s), "seconds": len(clip.time_s) * clip.frame_s}),
              flush=True)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.animation", description=__doc__.split("\n")[0])
    ap.add_argument("paths", nargs="+", type=str, help="MCAP OUT.gif")
    ap.add_argument("--speed", type=float, default=1.0, help="the commanded forward speed of the episode shown")
    ap.add_argument("--renderer", choices=RENDERERS, default="mujoco")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)  # animate_all's renderer process
    args = ap.parse_args(argv)
    if args.child:
        _child(args.paths, args.speed)
        return
    if len(args.paths) != 2:
        ap.error("give one MCAP file and one output GIF")
    mcap, out = Path(args.paths[0]), Path(args.paths[1])
    a = animate_all([(mcap, out)], args.speed, args.renderer).get(out)
    if a is None:
        sys.exit(f"{mcap}: no logged episode at {args.speed:g} m/s")
    print(f"{out}: {a.frames} frames ({a.seconds:g} s), {a.renderer} renderer, {out.stat().st_size / 1024:.0f} KiB")


if __name__ == "__main__":
    main()
