"""Telling a real Ctrl-C from a KeyboardInterrupt (or SystemExit...) that user code raised.

A controller pair written in Python runs inside a trial, and whatever it raises fails that
trial only (docs/controllers.md). A KeyboardInterrupt is the exception to the exception:
when the user pressed Ctrl-C, it must stop the run. Python delivers SIGINT to the main
thread only, so a KeyboardInterrupt on any other thread (a study's worker, a Dask worker) is
always the code's own; on the main thread, `noting_ctrl_c()` notes each SIGINT before the
usual handler raises, and `is_ctrl_c` asks whether one came.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_pressed = threading.Event()


def is_ctrl_c(exc: BaseException) -> bool:
    """Whether `exc` is a real Ctrl-C: a KeyboardInterrupt on the main thread after SIGINT
    came while `noting_ctrl_c()` watched (anything else that a pair raises is its failure)."""
    return (isinstance(exc, KeyboardInterrupt) and _pressed.is_set()
            and threading.current_thread() is threading.main_thread())


@contextmanager
def noting_ctrl_c() -> Iterator[None]:
    """Within: every SIGINT is noted, then handled as before (on the main thread only; a
    SIGINT that is ignored, or that kills the process, raises nothing and needs no note)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if not callable(previous):
        yield
        return

    def note(signum: int, frame: object) -> None:
        """Note the SIGINT, then let the handler that was there raise."""
        _pressed.set()
        previous(signum, frame)  # type: ignore[operator]

    _pressed.clear()
    signal.signal(signal.SIGINT, note)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
