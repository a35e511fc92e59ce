"""Where a learning run's trials run: in this process, on a local pool, or on a Dask cluster.

:func:`make_executor` gives a process pool on the local cores (or, for one worker, a serial
executor in this process), or with ``dask`` a :class:`DaskExecutor` on a cluster's scheduler
(``tcp://HOST:PORT``) or on a ``dask.distributed.LocalCluster`` it starts on 127.0.0.1
(``local``). Every trial worker opens its own hand once
(:class:`~handio.learning.evaluator.HandCache`), on either.

A learner killed by SIGKILL, or by SIGTERM's default action, never shuts its pool down;
without :func:`_die_with_parent` its workers would wait on their task queue for ever, each
holding a simulator.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any

from gist.optional import MissingDependency
from handio.errors import ConfigError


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


DASK_INSTALL = "pip install 'handio[dask]'"
"""How to install what :class:`DaskExecutor` needs (``dask`` and ``distributed``)."""


def require_distributed() -> Any:
    """Import and return ``distributed``.

    Raises:
        MissingDependency: it is not installed (the message says how to install it).
    """
    try:
        import distributed
    except ImportError as exc:
        raise MissingDependency(f"learning on a Dask cluster needs dask.distributed: {DASK_INSTALL}") from exc
    return distributed


class DaskExecutor(Executor):
    """Trials on a Dask cluster: a scheduler's address, or a local cluster started for the run.

    ``tcp://HOST:PORT`` connects to a running scheduler (its workers need handio installed);
    ``local`` starts a ``dask.distributed.LocalCluster`` of ``workers`` single-threaded worker
    processes bound to 127.0.0.1 (no dashboard), closed with the executor. Results come back in
    the order asked, so a run on a cluster is the run on a local pool.

    Args:
        address: ``local`` or the scheduler's ``tcp://HOST:PORT``.
        workers: worker processes of a local cluster (ignored for an address).

    Raises:
        MissingDependency: dask.distributed is not installed (the message says how to install it).
        ConfigError: ``address`` is neither ``local`` nor ``tcp://HOST:PORT``, or the scheduler
            cannot be reached.
    """

    def __init__(self, address: str, workers: int = 1) -> None:
        if address != "local" and not (address.startswith("tcp://") and address.count(":") == 2):
            raise ConfigError(f"--dask: {address!r} is neither 'local' nor a scheduler's tcp://HOST:PORT")
        distributed = require_distributed()
        self._cluster: Any = None
        try:
            if address == "local":
                self._cluster = distributed.LocalCluster(
                    n_workers=max(1, workers),
                    threads_per_worker=1,  # a hand per worker process: hands are not thread-safe
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                )
                self._client = distributed.Client(self._cluster)
            else:
                self._client = distributed.Client(address, timeout=10)
        except OSError as exc:  # refused, unreachable, timed out
            self.shutdown()
            raise ConfigError(f"--dask {address}: cannot reach the scheduler: {exc}") from None
        self.address = address
        self._executor = self._client.get_executor()

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future:  # noqa: D102
        return self._executor.submit(fn, *args, **kwargs)

    def map(  # noqa: D102
        self, fn: Any, *iterables: Iterable[Any], timeout: float | None = None, chunksize: int = 1
    ) -> Iterator[Any]:
        return self._executor.map(fn, *iterables, timeout=timeout)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Close the client, and the local cluster if this executor started one."""
        client = getattr(self, "_client", None)
        if client is not None:
            client.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def make_executor(workers: int | None = None, *, dask: str | None = None) -> Executor:
    """Where trials run: a process pool on the local cores (``workers`` None: all of them; 1: in
    this process), or with ``dask`` a :class:`DaskExecutor` (``local`` or ``tcp://HOST:PORT``).

    The pool's workers end with this process, however it ends (:func:`_die_with_parent`).

    Raises:
        MissingDependency: ``dask`` given, and dask.distributed is not installed.
        ConfigError: a bad ``dask`` address, or a scheduler that cannot be reached.
    """
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ValueError(f"workers: {workers!r} must be at least 1")
    if dask is not None:
        return DaskExecutor(dask, n)
    if n == 1:
        return SerialExecutor()
    return ProcessPoolExecutor(max_workers=n, initializer=_die_with_parent, initargs=(os.getpid(),))
