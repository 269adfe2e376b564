"""An animation of a job's evaluation episode at one speed, rendered from its eval.mcap alone (no
simulation, so old runs get one too), as a small GIF for the report.

Two renderers:
- "mujoco": MuJoCo's offscreen renderer on the model the log's config describes, posed from the
  logged base pose and joint angles, the camera following the base from beside, a little ahead and
  above. It needs an OpenGL backend (MUJOCO_GL=egl or osmesa), which MuJoCo fixes when it is
  imported, so it runs in a child process with MUJOCO_GL set (egl unless the user chose another);
- "matplotlib": a side view (x-z) drawn from the logged link frames (/tf) and foot positions. It
  always works; the report uses it when the first fails.

Both colour the legs by LEG_COLOURS (front blue, hind red; left dark, right light), turn a foot yellow
while it is on the ground, let the floor slide by, play 25 frames/s in real time, and draw the footfall
strip (each leg's stance over the clip, a cursor at the frame) under the picture.

    python -m analysis.render.animation RUN_DIR/eval.mcap OUT.gif [--speed 1] [--renderer mujoco|matplotlib]
    gait-sweep animate RUN_DIR_OR_POLICY OUT.mp4 --speed 2 --duration 5   # a policy, evaluated first

A report animates all its jobs at once (`animate_all`): a few child processes, one per CPU, each reading
its share of the logs once for all the speeds shown, and of a log only the envs shown (read_for_clips),
so MuJoCo's start-up and a log's reading are paid once.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.load.results import logged_footfall
from gait_sweep.config import DIAGRAM_LEGS, LEGS
from gait_sweep.logs.mcap_log import McapContents, envs_at, episode_at, read_mcap

CLIP_S = 2.0  # the episode's last 2 s: 2-9 strides of the steady gait, or all of it if it ran less
FRAME_STEPS = 2  # every 2nd policy step: 25 frames/s of a 50 Hz log, played in real time
WIDTH, HEIGHT = 320, 240
RENDERERS = ("mujoco", "matplotlib")
SKY = (236, 241, 248)
# front legs blue, hind legs red; left legs dark, right legs light: a gait's pairs read at a glance
LEG_COLOURS = {"LF": (31, 70, 160), "RF": (120, 165, 235), "LH": (165, 30, 30), "RH": (240, 140, 120)}
CONTACT = (250, 205, 20)  # a foot on the ground
STRIP_ROW = 7  # px per leg in the footfall strip under the picture
STRIP_LEGS = DIAGRAM_LEGS  # the strip's rows, top to bottom (the paper's Figure 2 order)


def footfall_strip(contact: np.ndarray, frame: int, width: int = WIDTH) -> np.ndarray:
    """(4 STRIP_ROW + 2, width, 3) uint8: each leg's stance over the whole clip as a bar in its colour
    (swing white), a black cursor at `frame`: the footfall diagram, read while the clip plays."""
    n = len(contact)
    col = np.minimum((np.arange(width) * n) // width, n - 1)  # the frame each pixel column shows
    strip = np.full((4 * STRIP_ROW + 2, width, 3), 255, dtype=np.uint8)
    for r, leg in enumerate(STRIP_LEGS):
        on = contact[col, LEGS.index(leg)]
        strip[2 + r * STRIP_ROW: 2 + (r + 1) * STRIP_ROW - 1, on] = LEG_COLOURS[leg]
    x = min(width - 1, (frame * width) // n + width // (2 * n))
    strip[:, max(0, x - 1): x + 1] = 0
    return strip


def _with_strip(image: np.ndarray, contact: np.ndarray, frame: int, caption: str = "") -> np.ndarray:
    picture = _with_caption(np.ascontiguousarray(image[:, :, :3]), caption) if caption else image[:, :, :3]
    return np.concatenate([picture, footfall_strip(contact, frame, image.shape[1])], axis=0)


def _with_caption(image: np.ndarray, text: str) -> np.ndarray:
    """The caption in the frame's top left, dark on a light band, so it reads on any background."""
    from PIL import Image, ImageDraw

    im = Image.fromarray(image)
    draw = ImageDraw.Draw(im)
    box = draw.textbbox((4, 3), text)
    draw.rectangle((box[0] - 2, box[1] - 2, box[2] + 2, box[3] + 2), fill=(255, 255, 255))
    draw.text((4, 3), text, fill=(20, 20, 20))
    return np.asarray(im)


def caption(clip: "Clip") -> str:
    """What a frame says: the gait commanded and the command, what the footfall classifier names the
    clip, and the speed the base moved at over it."""
    gait = json.loads(clip.config_json or "{}").get("gait", {}).get("name", "?")
    span = float(clip.time_s[-1] - clip.time_s[0]) if len(clip.time_s) > 1 else 0.0
    speed = float(np.linalg.norm(clip.qpos[-1, :2] - clip.qpos[0, :2]) / span) if span > 0 else 0.0
    named = clip.named.replace("_", " ")
    command = clip.label.split(" #")[0]
    return f"{gait.replace('_', ' ')} at {command} | footfalls: {named} | {speed:.2f} m/s"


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
    named: str  # the gait the clip's footfalls name, every step of it (not only the frames) at the physics step


def read_for_clips(mcap: Path, clips: list[tuple[float, str | None]]) -> McapContents:
    """A log read for its clips at these (speed, gait) only: its episode records, then the steps of the
    one env each clip shows; not the link frames (/tf), which only the matplotlib renderer draws, nor the
    other envs. A fifth of the decoding of the whole log for a grid job's three clips."""
    episodes = read_mcap(mcap, lambda topic: topic.endswith("/episode"))
    shown = {envs[0] for speed, gait in clips if (envs := envs_at(episodes, speed, gait))}
    return read_mcap(mcap, {f"/env{e}/{kind}" for e in shown for kind in ("episode", "step")}.__contains__)


def read_clip(mcap: Path | McapContents, speed: float = 1.0, clip_s: float = CLIP_S, gait: str | None = None) -> Clip:
    """The clip of a log (a path, or one already read): the last `clip_s` of its episode at `speed`
    (in a gait set's log, of the env on member `gait`); a log read for its clips (read_for_clips) gives
    a clip without link frames."""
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
                frame_s=FRAME_STEPS * float(start["policy_dt"]),
                named=logged_footfall(start, steps[keep[0]:], transient_s=0.0).gait)


PALETTE_COLOURS = 64
PALETTE_SAMPLES = 12  # frames that make the one palette of a GIF


def write_gif(frames: list[np.ndarray], path: Path, frame_s: float) -> None:
    """A GIF in one palette made from frames across the clip, so colours do not flicker frame to frame."""
    from PIL import Image

    sample = frames[:: max(1, len(frames) // PALETTE_SAMPLES)]
    palette = Image.fromarray(np.concatenate(sample, axis=0)).quantize(colors=PALETTE_COLOURS,
                                                                        method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 * frame_s),
                   loop=0, optimize=True)
    tmp.replace(path)


def write_mp4(frames: list[np.ndarray], path: Path, frame_s: float) -> None:
    """An H.264 MP4 through imageio's ffmpeg plugin (its ffmpeg binary comes with the imageio-ffmpeg wheel)."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part.mp4")
    with imageio.get_writer(tmp, fps=1.0 / frame_s, codec="libx264", quality=7, macro_block_size=2,
                            ffmpeg_log_level="error") as writer:
        for f in frames:
            writer.append_data(f)
    tmp.replace(path)


def write_animation(frames: list[np.ndarray], path: Path, frame_s: float) -> None:
    """The frames as a GIF or an MP4, by the file's suffix."""
    if Path(path).suffix.lower() == ".mp4":
        write_mp4(frames, Path(path), frame_s)
    else:
        write_gif(frames, Path(path), frame_s)


def render_matplotlib(clip: Clip) -> list[np.ndarray]:
    """Side view from the logged link frames: per leg hip -> thigh -> shank -> foot in its LEG_COLOURS
    colour, a foot yellow while it is in contact, ticks on the floor that slide by as the robot moves
    (the view follows the base), the footfall strip underneath."""
    text = caption(clip)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(WIDTH / 80, HEIGHT / 80), dpi=80)
    out = []
    for f in range(len(clip.time_s)):
        ax.clear()
        x0 = clip.qpos[f, 0]
        ax.axhline(0.0, color="0.4", lw=1.5)
        ticks = np.arange(np.floor((x0 - 1.0) * 4) / 4, x0 + 1.0, 0.25)  # a mark every 25 cm of floor
        ax.vlines(ticks, -0.04, 0.0, color="0.4", lw=1)
        for k, leg in enumerate(LEGS):
            chain = [clip.links[f"{leg}_{part}"][f] for part in ("HIP", "THIGH", "SHANK") if f"{leg}_{part}" in clip.links]
            pts = np.array(chain + [clip.feet[f, k]])
            colour = np.array(LEG_COLOURS[leg]) / 255
            ax.plot(pts[:, 0], pts[:, 2], "-", color=colour, lw=2.5, solid_capstyle="round")
            face = np.array(CONTACT) / 255 if clip.contact[f, k] else "white"
            ax.plot(*clip.feet[f, k, [0, 2]], "o", ms=7, color=colour, mfc=face)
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
        out.append(_with_strip(np.asarray(fig.canvas.buffer_rgba()), clip.contact, f, text))
    plt.close(fig)
    return out


def _visual_spec(cfg):
    """The run's model as a spec, dressed for the camera: its collision shapes hidden (the shank's
    covers 60% of the shank), a visual capsule over each whole link to the foot in the leg's colour,
    a foot sphere per leg, a checkered floor that shows motion. Visual geoms collide with nothing and
    weigh nothing; the physics of the model is not what is rendered anyway (poses come from the log)."""
    import mujoco

    from gait_sweep.sim.robot import BASE, build_spec

    spec = build_spec(cfg.robot, cfg.control, cfg.env)
    for g in spec.geoms:
        if g.type != mujoco.mjtGeom.mjGEOM_PLANE:
            g.rgba = [0.35, 0.37, 0.42, 1.0] if g.name == BASE else [0, 0, 0, 0]
    spec.add_texture(name="checker", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.9, 0.9, 0.88], rgb2=[0.72, 0.74, 0.76], width=64, height=64)
    mat = spec.add_material(name="floor")
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "checker"
    mat.texrepeat = [2, 2]  # 50 cm squares
    mat.texuniform = True
    for g in spec.geoms:
        if g.type == mujoco.mjtGeom.mjGEOM_PLANE:
            g.material, g.rgba = "floor", [1, 1, 1, 1]
    col = cfg.robot.collision
    for leg in LEGS:
        legcfg = cfg.robot.legs[leg]
        rgba = [*(c / 255 for c in LEG_COLOURS[leg]), 1.0]
        thigh, shank = spec.body(f"{leg}_THIGH"), spec.body(f"{leg}_SHANK")
        thigh_end = np.asarray(legcfg.KFE.anchor) - np.asarray(legcfg.HFE.anchor)
        foot = np.asarray(legcfg.foot_centre) - np.asarray(legcfg.KFE.anchor)
        for body, end, radius in ((thigh, thigh_end, col.thigh_radius), (shank, foot, 0.7 * col.shank_radius)):
            g = body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, *end], size=[radius, 0, 0], rgba=rgba)
            g.contype = g.conaffinity = 0
            g.mass = 0.0
        g = shank.add_geom(name=f"{leg}_foot_visual", type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=foot,
                           size=[1.4 * cfg.robot.foot.radius, 0, 0], rgba=rgba)
        g.contype = g.conaffinity = 0
        g.mass = 0.0
    return spec


def render_mujoco(clip: Clip) -> list[np.ndarray]:
    """MuJoCo's renderer on the logged config's model dressed by _visual_spec, posed frame by frame
    (kinematics only), a foot yellow while in contact, the footfall strip underneath."""
    text = caption(clip)
    import mujoco
    from omegaconf import OmegaConf

    from gait_sweep.config import Config, validate

    cfg = validate(OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.create(json.loads(clip.config_json))))
    m = _visual_spec(cfg).compile()
    m.vis.headlight.ambient[:] = 0.45
    m.vis.headlight.diffuse[:] = 0.6
    feet = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot_visual") for leg in LEGS]
    leg_rgba = [m.geom_rgba[g].copy() for g in feet]
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()  # a free camera following the base
    cam.distance, cam.azimuth, cam.elevation = 1.9, 110.0, -22.0  # beside and a little ahead, above: all four feet in view
    out = []
    with mujoco.Renderer(m, HEIGHT, WIDTH) as renderer:
        for f in range(len(clip.time_s)):
            d.qpos[:] = clip.qpos[f]
            for k, g in enumerate(feet):
                m.geom_rgba[g] = (*(c / 255 for c in CONTACT), 1.0) if clip.contact[f, k] else leg_rgba[k]
            mujoco.mj_kinematics(m, d)
            cam.lookat[:] = (clip.qpos[f, 0], clip.qpos[f, 1], 0.35)
            renderer.update_scene(d, camera=cam)
            frame = renderer.render().copy()
            frame[frame.sum(axis=-1) == 0] = SKY  # no skybox in the model: the background is black
            out.append(_with_strip(frame, clip.contact, f, text))
    return out


@dataclass(frozen=True)
class Animation:
    path: Path
    renderer: str  # one of RENDERERS
    frames: int
    seconds: float  # of the episode shown


def animate_all(items: list[tuple], speed: float = 1.0, renderer: str = "mujoco", clip_s: float = CLIP_S,
                workers: int | None = None) -> dict[Path, Animation]:
    """Write an animation per (log, out) or (log, out, gait set member) at `speed`, or per (log, out, gait,
    speed); returns out -> what was written. "mujoco" renders in child processes with an OpenGL backend,
    each log read once for all its clips, the logs shared out over `workers` of them (default: one per CPU
    this process may use); whatever they did not write (no GL, any failure) is drawn by matplotlib here.
    A log without an episode at a clip's speed is left out."""
    clips = [(it[0], Path(it[1]), it[2] if len(it) > 2 else None, float(it[3]) if len(it) > 3 else speed)
             for it in items]
    done = _render_mujoco_children(clips, clip_s, workers) if renderer == "mujoco" and clips else {}
    read: McapContents | None = None
    for log, out, gait, at in sorted((c for c in clips if c[1] not in done), key=lambda c: str(_log_path(c[0]))):
        if not isinstance(log, McapContents):  # each log read once, whole: this renderer draws the link frames
            read = read if read is not None and read.path == Path(log) else read_mcap(log)
            log = read
        try:
            clip = read_clip(log, at, clip_s=clip_s, gait=gait)
        except ValueError:
            continue
        write_animation(render_matplotlib(clip), out, clip.frame_s)
        done[out] = Animation(out, "matplotlib", len(clip.time_s), len(clip.time_s) * clip.frame_s)
    return done


def _log_path(log: Path | McapContents) -> Path:
    return log.path if isinstance(log, McapContents) else Path(log)


def _render_mujoco_children(clips: list[tuple], clip_s: float, workers: int | None) -> dict[Path, Animation]:
    """The clips rendered by MuJoCo in child processes that run at once, a log's clips all in one of them."""
    from gait_sweep.run.resources import available_cpus

    by_log: dict[Path, list[tuple]] = {}
    for log, out, gait, at in clips:
        by_log.setdefault(_log_path(log), []).append((out, gait, at))
    logs = list(by_log.items())
    n = max(1, min(workers or available_cpus(), len(logs)))
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
    children = []
    for share in (logs[k::n] for k in range(n)):
        args = [str(x) for path, own in share for out, gait, at in own for x in (path, out, gait or NO_GAIT, at)]
        cmd = [sys.executable, "-m", "analysis.render.animation", "--child", "--duration", str(clip_s), *args]
        children.append((subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True),
                         60 + 30 * len(args) // 4))
    done: dict[Path, Animation] = {}
    deadline = time.monotonic() + max(limit for _, limit in children)
    for child, _ in children:
        try:
            stdout, _ = child.communicate(timeout=max(1.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            child.kill()
            stdout, _ = child.communicate()
        for line in stdout.splitlines():
            if line.startswith("{"):
                rec = json.loads(line)
                done[Path(rec["out"])] = Animation(Path(rec["out"]), "mujoco", int(rec["frames"]), float(rec["seconds"]))
    return done


NO_GAIT = "-"  # the child's placeholder for "the log's one gait"


def _child(quads: list[str], clip_s: float) -> None:
    """In a process whose MuJoCo has an OpenGL backend: render each (mcap, out, gait, speed), a log read
    once for the clips that follow it, one JSON line each."""
    clips = [(Path(m), Path(o), None if g == NO_GAIT else g, float(v))
             for m, o, g, v in zip(quads[::4], quads[1::4], quads[2::4], quads[3::4])]
    read: McapContents | None = None
    for mcap, out, gait, speed in clips:
        try:
            if read is None or read.path != mcap:
                read = read_for_clips(mcap, [(v, g) for m, _, g, v in clips if m == mcap])
            clip = read_clip(read, speed, clip_s=clip_s, gait=gait)
            write_animation(render_mujoco(clip), Path(out), clip.frame_s)
        except Exception as exc:  # noqa: BLE001 - the parent draws this one with matplotlib
            print(f"{mcap}: {type(exc).__name__}: {exc}", file=sys.stderr)
            continue
        print(json.dumps({"out": str(out), "frames": len(clip.time_s), "seconds": len(clip.time_s) * clip.frame_s}),
              flush=True)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.render.animation", description=__doc__.split("\n")[0])
    ap.add_argument("paths", nargs="+", type=str, help="MCAP OUT (.gif or .mp4)")
    ap.add_argument("--speed", type=float, default=1.0, help="the commanded forward speed of the episode shown")
    ap.add_argument("--duration", type=float, default=CLIP_S, help="seconds shown: the episode's last (default %(default)s)")
    ap.add_argument("--renderer", choices=RENDERERS, default="mujoco")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)  # animate_all's renderer process
    args = ap.parse_args(argv)
    if args.child:
        _child(args.paths, args.duration)
        return
    if len(args.paths) != 2:
        ap.error("give one MCAP file and one output .gif or .mp4")
    mcap, out = Path(args.paths[0]), Path(args.paths[1])
    animate_one(mcap, out, args.speed, args.duration, args.renderer)


def check_output(out: Path) -> None:
    """One line of error (exit 2) unless out names a format written here, before any episode is run."""
    if out.suffix.lower() not in (".gif", ".mp4"):
        sys.exit(f"error: {out}: the output is a .gif or an .mp4")


def animate_one(mcap: Path, out: Path, speed: float, duration: float, renderer: str) -> None:
    """One animation of a log's episode at `speed`, its last `duration` s, with a line saying what was
    written (or one line of error, exit 2)."""
    check_output(out)
    a = animate_all([(mcap, out)], speed, renderer, clip_s=duration).get(out)
    if a is None:
        sys.exit(f"error: {mcap}: no logged episode at {speed:g} m/s")
    print(f"{out}: {a.frames} frames ({a.seconds:g} s), {a.renderer} renderer, {out.stat().st_size / 1024:.0f} KiB")


if __name__ == "__main__":
    main()
