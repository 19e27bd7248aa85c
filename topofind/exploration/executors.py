"""Where the designs run: any `concurrent.futures.Executor`.

``"process"`` (the default) is a process pool of ``workers`` single-threaded processes (SuperLU
and the eigen-solver are serial: parallelism belongs to the designs, and one BLAS thread per
process avoids oversubscribing the cores); ``"serial"`` runs every task in the calling process
(one worker, tests, debugging); ``"dask"`` submits to a Dask cluster through
``distributed.Client(address).get_executor()`` (the ``dask`` extra), and refuses clearly when no
scheduler answers within ``timeout`` seconds.

Examples
--------
>>> with open_executor("serial") as (ex, what):
...     ex.submit(sum, [1, 2, 3]).result(), what
(6, 'in this process')
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager

from topofind.errors import InputError

__all__ = ["SerialExecutor", "open_executor", "EXECUTORS"]

EXECUTORS = ("process", "serial", "dask")
_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


class SerialExecutor(Executor):
    """Runs each task at submission, in this process (exceptions go into the future)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - the future carries it, as a pool's would
            if isinstance(exc, KeyboardInterrupt):
                raise
            future.set_exception(exc)
        return future


def _collect_quietly() -> None:
    """Collect the half-made Client now: its finaliser would print a traceback at exit."""
    import gc

    hook, sys.unraisablehook = sys.unraisablehook, lambda *args: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook


def _single_threaded() -> None:
    for name in _THREAD_VARIABLES:
        os.environ[name] = "1"


@contextmanager
def open_executor(kind: str = "process", workers: int | None = None, scheduler: str | None = None,
                  timeout: float = 10.0):
    """Yield ``(executor, description)``; shut it down on leaving."""
    if kind not in EXECUTORS:
        raise InputError(f"--executor {kind!r}: expected one of {', '.join(EXECUTORS)}")
    if kind != "dask" and scheduler:
        raise InputError("--scheduler is for --executor dask")
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    if kind == "serial" or (kind == "process" and workers == 1):
        yield SerialExecutor(), "in this process"
        return
    if kind == "process":
        n = workers or os.cpu_count() or 1
        # children inherit the environment: set one BLAS thread before they start
        saved = {k: os.environ.get(k) for k in _THREAD_VARIABLES}
        _single_threaded()
        method = "forkserver" if sys.platform.startswith("linux") else "spawn"
        pool = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context(method),
                                   initializer=_single_threaded)
        try:
            yield pool, f"{n} worker processes"
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        else:
            pool.shutdown(wait=True)
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        return
    if not scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS (e.g. tcp://10.0.0.5:8786)")
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--executor dask needs Dask: pip install 'topofind[dask]'") from None
    try:
        client = Client(scheduler, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        _collect_quietly()
        raise InputError(f"--scheduler {scheduler}: no Dask scheduler answers there within {timeout:g} s ({exc.__class__.__name__})") from None
    except ValueError as exc:
        _collect_quietly()
        raise InputError(f"--scheduler {scheduler}: not a scheduler address ({exc})") from None
    try:
        n = len(client.scheduler_info().get("workers", {}))
        yield client.get_executor(), f"the Dask cluster at {scheduler} ({n} workers)"
    finally:
        client.close()
