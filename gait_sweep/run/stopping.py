"""How a job stops on SIGTERM (what a scheduler sends before it pre-empts or cancels a job) or Ctrl-C.

Outside training the job stops at once. While it trains, the first signal asks the trainer to finish the
iteration it is in and checkpoint it, so a stop costs at most that iteration, where it had cost up to a
save interval (50 iterations, about 2 minutes of a torque job here); a second signal stops at once. The
same command resumes either way.

A sweep whose launcher runs its jobs in worker processes (joblib) passes a SIGTERM on to its running
jobs, waits for each to checkpoint and end, and ends in one line.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path

SWEEP_STOP_WAIT_S = 120.0  # how long a stopped sweep waits for its jobs' last iterations


class Interrupted(BaseException):
    """SIGTERM, raised in the main thread so that training's cleanup runs as for Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_interrupted(signum, frame):
    raise Interrupted(signum)


def raise_on_sigterm() -> None:
    """SIGTERM ends the job like Ctrl-C, unless a launcher (submitit) installed its own handler."""
    try:
        if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
            signal.signal(signal.SIGTERM, _raise_interrupted)
    except ValueError:  # not the main thread: leave the default
        pass


def stopped_by(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)


# the handlers a stop at the iteration's end stands in for; any other (submitit's SIGTERM) is left alone
_DEFERRABLE = {signal.SIGINT: (signal.default_int_handler,), signal.SIGTERM: (_raise_interrupted, signal.SIG_DFL)}


class StopAtIteration:
    """Around a training loop: a signal is remembered, and `check` (at each iteration's end) saves a
    checkpoint of that iteration and stops; a second signal stops at once. On leaving, a stop asked for
    after the last check (the loop had ended) is raised then."""

    def __init__(self):
        self.signum: int | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> StopAtIteration:
        for sig, ours in _DEFERRABLE.items():
            try:
                current = signal.getsignal(sig)
                if current in ours:
                    self._previous[sig] = current
                    signal.signal(sig, self._request)
            except ValueError:  # not the main thread: signals stop the job at once, as before
                break
        return self

    def _request(self, signum, frame) -> None:
        if self.signum is not None:
            raise stopped_by(signum)
        self.signum = signum
        print(f"{signal.Signals(signum).name}: stopping at the end of this iteration, with a checkpoint "
              "(again to stop at once)", file=sys.stderr, flush=True)

    def check(self, save: Callable[[], None]) -> None:
        if self.signum is not None:
            save()
            raise stopped_by(self.signum)

    def __exit__(self, exc_type, exc, tb) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}
        if exc_type is None and self.signum is not None:
            raise stopped_by(self.signum)


def stop_sweep_on_sigterm(sweep_dir: Path) -> None:
    """In the sweep's own process, whose launcher runs the jobs in workers: a SIGTERM goes on to every
    running job (the holders of the job directories' locks), each checkpoints its iteration and ends,
    and then the sweep ends in one line, where the launcher would report its lost workers in a
    traceback. A second SIGTERM, passed on as well, stops the jobs at once."""
    def handler(signum, frame):
        from gait_sweep.run.rundir import run_dirs
        from gait_sweep.run.status import lock_holder

        held = [(d, lock_holder(d)) for d in run_dirs(sweep_dir)]
        jobs = [(d, pid) for d, pid in held if pid is not None and pid > 0 and pid != os.getpid()]
        for _, pid in jobs:
            try:
                os.kill(pid, signum)
            except ProcessLookupError:
                pass
        deadline = time.time() + SWEEP_STOP_WAIT_S
        while any(lock_holder(d) is not None for d, _ in jobs) and time.time() < deadline:
            time.sleep(0.2)
        left = sum(lock_holder(d) is not None for d, _ in jobs)
        late = f"; {left} still running after {SWEEP_STOP_WAIT_S:.0f} s, ended with the sweep" if left else ""
        print(f"sweep stopped ({signal.Signals(signum).name}): {len(jobs) - left} running job(s) checkpointed "
              f"where they were{late}; the same command resumes", file=sys.stderr, flush=True)
        os._exit(128 + signum)  # the workers go with it (they die with their parent)

    signal.signal(signal.SIGTERM, handler)
