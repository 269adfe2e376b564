"""How a job stops on SIGTERM (what a scheduler sends before it pre-empts or cancels a job) or Ctrl-C.

Outside training the job stops at once. While it trains, the first signal asks the trainer to finish the
iteration it is in and checkpoint it, so a stop costs at most that iteration, where it had cost up to a
save interval (50 iterations, about 2 minutes of a torque job here); a second signal stops at once. The
same command resumes either way.

A sweep whose launcher runs its jobs in worker processes (joblib) passes a SIGTERM on to its running
jobs, starts no other, and ends in one line once they have checkpointed.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path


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


def stop_sweep_on_signal(sweep_dir: Path) -> None:
    """In the sweep's own process, whose launcher runs the jobs in workers: a SIGTERM or Ctrl-C leaves
    the marker that no job is to start, and goes on as a SIGTERM to every running job (the holders of
    the job directories' locks), which checkpoints its iteration and returns to the launcher. Its worker
    lives on, so the launcher never takes it for lost and kills the others mid-iteration. The sweep then
    ends, and `stopped_sweep` says so. A second signal, passed on as well, stops the jobs at once; a
    third leaves them to the launcher, as before this handler.
    The workers, told by FORWARDED_ENV, leave Ctrl-C to this process (ignore_forwarded_interrupt): a
    terminal's Ctrl-C reaches them too, and would count as the first of two signals."""
    def handler(signum, frame):
        from gait_sweep.run.rundir import lock_holder, run_dirs, write_text

        count = _STOPPED.get("count", 0) + 1
        if count == 1:
            print(f"{signal.Signals(signum).name}: the sweep's running jobs checkpoint the iteration they are in "
                  "and no other job starts (again to stop them at once)", file=sys.stderr, flush=True)
        elif count > 2:  # the jobs were told twice and have not returned: the launcher's own way out
            raise KeyboardInterrupt
        _STOPPED.update(sweep_dir=Path(sweep_dir), signum=_STOPPED.get("signum", signum), count=count)
        write_text(Path(sweep_dir) / STOP_MARKER, f"{signum}\n")
        for pid in (lock_holder(d) for d in run_dirs(sweep_dir)):
            if pid is not None and pid > 0 and pid != os.getpid():
                try:
                    os.kill(pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass

    os.environ[FORWARDED_ENV] = "1"  # the launcher's workers, started after this, inherit it
    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, handler)


def ignore_forwarded_interrupt() -> None:
    """In a launcher's worker whose sweep passes its signals on (stop_sweep_on_signal): Ctrl-C is the
    sweep's to pass on, as the SIGTERM that stops this job at its iteration's end."""
    if os.environ.get(FORWARDED_ENV) == "1":
        signal.signal(signal.SIGINT, signal.SIG_IGN)


FORWARDED_ENV = "GAIT_SWEEP_SIGNALS_FORWARDED"
STOP_MARKER = "stopping"  # in a sweep directory while its stop is under way: no job of it starts
_STOPPED: dict = {}  # this process's stopped sweep: its directory and the signal


def sweep_stopping(sweep_dir: Path) -> bool:
    return (Path(sweep_dir) / STOP_MARKER).is_file()


def stopped_sweep() -> tuple[Path, int] | None:
    """The sweep this process stopped and the signal that stopped it (its marker removed), once the
    launcher has returned; None when it was not stopped."""
    if _STOPPED.get("signum") is None:
        return None
    (_STOPPED["sweep_dir"] / STOP_MARKER).unlink(missing_ok=True)
    return _STOPPED["sweep_dir"], _STOPPED["signum"]
