"""Per-step MCAP logs: writing (crash-safe), reading, and recovering unfinished files.

Layout of a gait_sweep MCAP file (JSON message encoding, every channel with a JSON schema, chunked,
zstd-compressed, indexed):

    /env<k>/episode   gait_sweep.Episode          once per episode: command, start pose and joints
    /env<k>/step      gait_sweep.Step             every policy step of env k (see STEP_SCHEMA)
    /tf               foxglove.FrameTransform     world -> env<k>/<body> for the base and every link
    /floor            foxglove.SceneUpdate        the floor, once
    /env<k>/robot     foxglove.SceneUpdate        the robot's shapes in its link frames, at each episode start
    /env<k>/arrows    foxglove.SceneUpdate        every step: ground reaction per foot, commanded and
                                                  measured velocity on the base

The step message carries the physics-rate joint torques and positions of its sub-steps, so every
energy definition (gait_sweep.mdp.energy) can be recomputed from the file alone. Metadata records hold
the run's config and what each env was doing.

Crash safety: `McapLog` writes to "<name>.part" and renames to "<name>" only after the summary and
footer are written; `read_mcap` reads a finished file through its index and an unfinished one
record by record, keeping every message of every complete chunk, and says how far it got.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from gait_sweep.logs.scene import published_schema
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS

PART_SUFFIX = ".part"

_VEC3 = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
_VEC = {"type": "array", "items": {"type": "number"}}
_MAT = {"type": "array", "items": _VEC}


def _obj(props: dict, title: str = "", description: str = "") -> dict:
    out = {"type": "object", "properties": props}
    if title:
        out["title"] = title
    if description:
        out["description"] = description
    return out


STEP_SCHEMA = _obj({
    "time": {"type": "number", "description": "s since the episode began"},
    "step": {"type": "integer", "description": "policy step within the episode"},
    "command": {**_VEC3, "description": "vx (m/s), vy (m/s), yaw rate (rad/s)"},
    "base": _obj({
        "position": {**_VEC3, "description": "world, m"},
        "orientation": _obj({k: {"type": "number"} for k in "xyzw"}, description="world quaternion"),
        "lin_vel": {**_VEC3, "description": "base frame, m/s"},
        "ang_vel": {**_VEC3, "description": "base frame, rad/s"},
    }),
    "joints": _obj({
        "position": {**_VEC, "description": "rad, LF RF LH RH x HAA HFE KFE"},
        "velocity": {**_VEC, "description": "rad/s"},
        "torque": {**_VEC, "description": "N m, applied during the last physics step"},
    }),
    "substeps": _obj({
        "joint_torque": {**_MAT, "description": "N m applied during each physics step of this policy step"},
        "joint_position": {**_MAT, "description": "rad at the end of each physics step"},
        "foot_contact": {"type": "array", "items": {"type": "array", "items": {"type": "boolean"}},
                         "description": "LF RF LH RH on the floor at the end of each physics step"},
    }),
    "feet": _obj({
        "contact": {"type": "array", "items": {"type": "boolean"}, "description": "LF RF LH RH"},
        "force": {**_MAT, "description": "contact force per foot, contact frame, N"},
        "position": {**_MAT, "description": "foot centres, world, m"},
    }),
    "desired_contact": {"type": "array", "items": {"type": "boolean"}, "description": "gait tracker's set"},
    "gait_match": {"type": "boolean"},
    "rewards": {"type": "object", "additionalProperties": {"type": "number"},
                "description": "each weighted reward term of eq. 4 at this step"},
    "energy": _obj({k: {"type": "number"} for k in ENERGY_DEFINITIONS},
                   description="eq. 23 since the episode began, J"),
    "aborts": {"type": "array", "items": {"type": "string"}, "description": "aborts that fired this step"},
}, title="gait_sweep.Step", description="one policy step of one env")

EPISODE_SCHEMA = _obj({
    "env": {"type": "integer"},
    "label": {"type": "string"},
    "episode": {"type": "integer", "description": "this env's episodes logged before this one"},
    "command": _VEC3,
    "start_position": {**_VEC3, "description": "base, world, m"},
    "start_joint_position": {**_VEC, "description": "rad"},
    "policy_dt": {"type": "number"},
    "physics_dt": {"type": "number"},
    "mass": {"type": "number", "description": "total robot mass, kg"},
}, title="gait_sweep.Episode", description="the start of one env's episode")

SCHEMAS = {
    "gait_sweep.Step": STEP_SCHEMA,
    "gait_sweep.Episode": EPISODE_SCHEMA,
    # Foxglove recognises these by name; their schemas are Foxglove's own (gait_sweep/foxglove/)
    "foxglove.FrameTransform": published_schema("foxglove.FrameTransform"),
    "foxglove.SceneUpdate": published_schema("foxglove.SceneUpdate"),
}


class McapLog:
    """A crash-safe MCAP writer of JSON messages: "<path>.part" until `close()` renames it to path.

    If the process dies, the .part file stays behind with every chunk written so far; `read_mcap`
    recovers them. If the block using it raises, the file is finished (valid) but keeps the .part name,
    so nothing mistakes it for a complete log.
    """

    def __init__(self, path: Path, metadata: dict[str, dict[str, str]] | None = None,
                 chunk_size: int = 1 << 20):
        self.path = Path(path)
        self.part = self.path.with_name(self.path.name + PART_SUFFIX)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.part, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="gait_sweep")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.messages = 0
        for name, data in (metadata or {}).items():
            self._writer.add_metadata(name, {k: str(v) for k, v in data.items()})

    def _channel(self, topic: str, schema: str) -> int:
        ch = self._channels.get(topic)
        if ch is None:
            sid = self._schemas.get(schema)
            if sid is None:
                sid = self._writer.register_schema(name=schema, encoding="jsonschema",
                                                   data=json.dumps(SCHEMAS[schema], separators=(",", ":")).encode())
                self._schemas[schema] = sid
            ch = self._writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
            self._channels[topic] = ch
        return ch

    def write(self, topic: str, schema: str, message: dict, log_time_ns: int) -> None:
        self._writer.add_message(self._channel(topic, schema), log_time=log_time_ns,
                                 data=json.dumps(message, separators=(",", ":")).encode(),
                                 publish_time=log_time_ns)
        self.messages += 1

    def flush(self) -> None:
        """End the chunk in progress and push it to disk: everything written so far survives a kill."""
        if not self._file.closed:
            self._writer.flush()
            os.fsync(self._file.fileno())

    def close(self, complete: bool = True) -> Path:
        """Finish the file (summary, index, footer); rename it into place if complete."""
        if self._file.closed:
            return self.path if complete else self.part
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        if complete:
            os.replace(self.part, self.path)
            return self.path
        return self.part

    def __enter__(self) -> "McapLog":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(complete=exc_type is None)


@dataclass
class McapContents:
    """What `read_mcap` found: decoded messages per topic, in file order, and how complete the file was."""

    path: Path
    messages: dict[str, list[tuple[int, dict]]] = field(default_factory=dict)  # topic -> (log_time ns, msg)
    schemas: dict[str, str] = field(default_factory=dict)  # topic -> schema name
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    complete: bool = True  # summary and footer present, read through the index
    bytes_read: int = 0
    bytes_total: int = 0
    note: str = ""

    @property
    def message_count(self) -> int:
        return sum(len(v) for v in self.messages.values())

    def topic(self, name: str) -> list[dict]:
        return [m for _, m in self.messages.get(name, [])]


def read_mcap(path: Path, topics: Callable[[str], bool] | None = None) -> McapContents:
    """Read a gait_sweep MCAP file, every topic or those `topics` keeps (what is not read is not decoded:
    most of an evaluation's messages are the link frames on /tf); an unfinished or truncated one is read
    as far as its complete records go (a chunk cut off mid-way is lost whole), with `complete=False` and
    a note saying so."""
    path = Path(path)
    out = McapContents(path=path, bytes_total=path.stat().st_size)
    with open(path, "rb") as f:
        try:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                raise ValueError("no summary section")
            kept = None if topics is None else [c.topic for c in summary.channels.values() if topics(c.topic)]
            for schema, channel, message in reader.iter_messages(topics=kept, log_time_order=False):
                _add(out, schema.name if schema else "", channel.topic, message)
            for md in reader.iter_metadata():
                out.metadata[md.name] = dict(md.metadata)
            out.bytes_read = out.bytes_total
            out.note = f"complete: {out.message_count} messages"
            return out
        except Exception:  # noqa: BLE001 - any failure of the indexed path means: read it as a stream
            out.messages.clear()
            out.metadata.clear()
    return _recover(path, out, topics)


def is_complete(path: Path) -> bool:
    """Whether an MCAP file was finished (its summary section reads), without decoding a message:
    `read_mcap` of a torque job's 1 kHz evaluation holds about half a gigabyte."""
    try:
        with open(path, "rb") as f:
            return make_reader(f).get_summary() is not None
    except Exception:  # noqa: BLE001 - whatever the index cannot give is an unfinished file
        return False


def _add(out: McapContents, schema: str, topic: str, message: Message) -> None:
    out.schemas.setdefault(topic, schema)
    out.messages.setdefault(topic, []).append((message.log_time, json.loads(message.data)))


def _recover(path: Path, out: McapContents, topics: Callable[[str], bool] | None = None) -> McapContents:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    out.complete = False
    pending: list[tuple[str, str, Message]] = []
    with open(path, "rb") as f:
        stream = StreamReader(f, emit_chunks=False)
        try:
            for record in stream.records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message) and (topics is None or topics(channels[record.channel_id].topic)):
                    ch = channels[record.channel_id]
                    pending.append((schemas[ch.schema_id].name if ch.schema_id in schemas else "", ch.topic, record))
                elif isinstance(record, Metadata):
                    out.metadata[record.name] = dict(record.metadata)
                out.bytes_read = f.tell()
            reason = "ended without a summary"
        except Exception as exc:  # noqa: BLE001 - the file ends mid-record: keep what came before
            reason = f"cut off ({type(exc).__name__}: {exc})"
    for schema, topic, message in pending:
        _add(out, schema, topic, message)
    out.note = (f"incomplete file {reason}: recovered {out.message_count} messages from the first "
                f"{out.bytes_read} of {out.bytes_total} bytes")
    return out


def logged_episodes(contents: McapContents, env: int) -> list[tuple[dict, list[dict]]]:
    """One env's episodes from a read log: (its gait_sweep.Episode message, its step messages in order)."""
    starts = contents.topic(f"/env{env}/episode")
    episodes: list[tuple[dict, list[dict]]] = []
    for msg in contents.topic(f"/env{env}/step"):
        if msg["step"] == 1 or not episodes:  # step 1 is the first step after a reset
            if len(episodes) >= len(starts):
                break  # steps of an episode whose start was not logged (file cut off)
            episodes.append((starts[len(episodes)], []))
        episodes[-1][1].append(msg)
    return episodes


def episode_at(contents: McapContents, vx: float, gait: str | None = None) -> tuple[int, dict, list[dict]] | None:
    """The first logged env whose first episode ran at forward command `vx` (and, in a gait set's log,
    followed member `gait`: its env label starts with the gait's name): (env, its Episode message, its
    steps), or None."""
    for env in envs_at(contents, vx, gait):
        found = logged_episodes(contents, env)
        if found:
            return env, *found[0]
    return None


def envs_at(contents: McapContents, vx: float, gait: str | None = None) -> list[int]:
    """The logged envs whose first episode ran at forward command `vx` (on member `gait`), in log order,
    from their Episode messages alone: a log read for those topics only says which envs' steps to read."""
    out = []
    for name, label in contents.metadata.get("gait_sweep.envs", {}).items():
        if gait is not None and not label.startswith(f"{gait} "):
            continue
        env = int(name[3:])
        starts = contents.topic(f"/env{env}/episode")
        if starts and abs(float(starts[0]["command"][0]) - vx) < 1e-9:
            out.append(env)
    return out


KILLED_SUFFIX = ".killed"  # a .part being finalised (finalize_part); picked up again if that is killed too


def finalize_part(part: Path) -> Path:
    """Turn an unfinished log (`<name>.mcap.part` of a killed process, or `<name>.mcap.part.killed`
    of a killed finalisation) into a complete `<name>.mcap` that any MCAP reader opens: the messages
    `read_mcap` recovers, in log-time order, the original metadata, and a `gait_sweep.recovered`
    record saying what was lost. The unfinished file is removed once the complete one is in place."""
    part = Path(part)
    source = part if part.name.endswith(KILLED_SUFFIX) else part.rename(part.with_name(part.name + KILLED_SUFFIX))
    name = source.name[: -len(PART_SUFFIX + KILLED_SUFFIX)]
    contents = read_mcap(source)
    metadata = dict(contents.metadata)
    metadata["gait_sweep.recovered"] = {"from": name + PART_SUFFIX, "note": contents.note}
    records = sorted(((t, topic, msg) for topic, msgs in contents.messages.items() for t, msg in msgs),
                     key=lambda r: r[0])
    target = source.with_name(name)
    with McapLog(target, metadata=metadata) as log:
        for t, topic, msg in records:
            log.write(topic, contents.schemas[topic], msg, t)
    source.unlink()
    return target
