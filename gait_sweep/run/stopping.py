"""How a job stops on SIGTERM (what a scheduler sends before it pre-empts or cancels a job) or Ctrl-C.

Outside training the job stops at once. While it trains, the first signal asks the trainer to finish the
iteration it is in and checkpoint it, so a stop costs at most that iteration, where it had cost up to a
save interval (50 iterations, about 2 minutes of a torque job here); a second signal stops at once. The
same command resumes either way.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable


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
