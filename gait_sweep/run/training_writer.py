"""The training's log writer, plugged into rsl-rl through its public interface (cfg["logger"] =
{"class_name": ..., ...}, an rsl_rl.utils.LogWriter): every scalar goes to TensorBoard as rsl-rl's own
writer files it, "/time" series included, and the console gets one line per iteration (tqdm's meter,
throughput, reward, tracking error, gait match) instead of rsl-rl's block."""

from __future__ import annotations

import sys
from pathlib import Path

from rsl_rl.utils import LogWriter
from tqdm import tqdm

CLASS_NAME = "gait_sweep.run.training_writer:TrainingWriter"
# rsl-rl also files these against the seconds trained, but only for its own TensorBoard writer
TIMED = ("Train/mean_reward", "Train/mean_episode_length")


class TrainingWriter(LogWriter):
    """TensorBoard plus a progress line per iteration.

    A writer opened on a run directory that already holds events (a resumed run, or one killed before
    its first checkpoint) purges them from its first step on, so nothing is counted twice. The line of
    an iteration is printed when its last scalar arrives (its episode length, once any episode ended),
    else when the next iteration's first does."""

    def __init__(self, log_dir: str, total_iterations: int):
        self.log_dir, self.total = log_dir, total_iterations
        self.out = sys.stdout  # the stream when training starts: rsl-rl's block is silenced around each log
        self.tb = None
        self.collect_s = self.learn_s = 0.0  # seconds over this writer's iterations (benchmarks read them)
        self.iterations, self.step, self.scalars = 0, None, {}

    def add_scalar(self, tag: str, scalar_value, global_step: int) -> None:
        if self.tb is None:
            self.tb = self._open(global_step)
        if global_step != self.step:
            self._end_iteration()
            self.step = global_step
        value = float(scalar_value)
        self.scalars[tag] = value
        if tag == "Perf/collection_time":
            self.collect_s += value
        elif tag == "Perf/learning_time":
            self.learn_s += value
        self.tb.add_scalar(tag, value, global_step)
        if tag in TIMED:
            self.tb.add_scalar(f"{tag}/time", value, int(self.collect_s + self.learn_s))
        if tag == TIMED[-1]:
            self._end_iteration()

    def stop(self) -> None:
        self._end_iteration()
        if self.tb is not None:
            self.tb.close()

    def _open(self, first_step: int):
        from torch.utils.tensorboard import SummaryWriter

        earlier = any(Path(self.log_dir).glob("events.out.tfevents.*"))
        return SummaryWriter(log_dir=self.log_dir, flush_secs=10, purge_step=first_step if earlier else None)

    def _end_iteration(self) -> None:
        s = self.scalars
        if not s:
            return
        self.iterations += 1
        print(progress_line(s, self.step, self.total, self.collect_s + self.learn_s, self.iterations),
              file=self.out, flush=True)
        self.scalars = {}


def progress_line(s: dict[str, float], step: int, total: int, elapsed_s: float, iterations: int) -> str:
    """One iteration's line from its scalars, as rsl-rl names them: where the training stands (tqdm's
    meter: iteration, time this sitting, time left at this sitting's pace), throughput and the metrics."""
    def value(tag: str, fmt: str, missing: str) -> str:
        return format(s[tag], fmt) if tag in s else missing

    meter = tqdm.format_meter(step + 1, total, elapsed_s, rate=iterations / elapsed_s if elapsed_s > 0 else None,
                              bar_format="{n_fmt:>5}/{total_fmt} [{elapsed}<{remaining}, {rate_inv_fmt}]")
    gait = f" | gait match {s['Metrics/gait_match']:.2f}" if "Metrics/gait_match" in s else ""
    taught = f" | bc loss {s['Loss/behavior']:.4f}" if "Loss/behavior" in s else ""  # a distillation's
    return (f"it {meter} | {value('Perf/total_fps', '7.0f', '    n/a')} steps/s "
            f"(collect {value('Perf/collection_time', '.2f', 'n/a')}s learn {value('Perf/learning_time', '.2f', 'n/a')}s) "
            f"| reward {value('Train/mean_reward', '8.2f', '     n/a')} | ep len {value(TIMED[-1], '6.0f', '   n/a')} "
            f"| vel err {value('Metrics/lin_vel_error', '.3f', 'n/a')} m/s{gait}{taught} "
            f"| lr {value('Loss/learning_rate', '.1e', 'n/a')}")
