"""Where a learning run's trials run: in this process, or on a pool whose workers end with it.

:func:`make_executor` gives a process pool on the local cores (or, for one worker, a serial
executor in this process). A learner killed by SIGKILL, or by SIGTERM's default action, never
shuts its pool down; without :func:`_die_with_parent` its workers would wait on their task
queue for ever, each holding a simulator.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any


class SerialExecutor(Executor):
    """Runs each call at submit time in this process (``--workers 1``; debugging, tests)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:  # noqa: D102
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
            future.set_exception(exc)
        return future


PARENT_POLL_S = 0.2
"""How often a pool worker looks whether the learner that started it is still there, s."""


def _die_with_parent(parent: int) -> None:
    """Pool worker initializer: end this worker when the learner that started it ends.

    A killed learner (SIGKILL, or SIGTERM's default action) never shuts its pool down, and its
    workers wait on their task queue for ever, each holding a simulator (about 140 MB). A
    daemon thread polls instead: when the worker's parent changes (the learner died and the
    worker was handed to init or a subreaper) or the learner's process is gone, the worker
    exits. One mechanism for every way the learner can die, on any POSIX system.
    """
    first = os.getppid()

    def alive() -> bool:
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # a process of another user took the number: ours is gone
            return False
        return True

    def watch() -> None:
        while os.getppid() == first and alive():
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="handio-parent-watch", daemon=True).start()


def make_executor(workers: int | None = None) -> Executor:
    """A process pool on the local cores (``workers`` None: all of them; 1: in this process).

    The pool's workers end with this process, however it ends (:func:`_die_with_parent`).
    """
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ValueError(f"workers: {workers!r} must be at least 1")
    if n == 1:
        return SerialExecutor()
    return ProcessPoolExecutor(max_workers=n, initializer=_die_with_parent, initargs=(os.getpid(),))
