"""Where the designs run: any `concurrent.futures.Executor`.

``"process"`` (the default) is a process pool of ``workers`` single-threaded processes (SuperLU
and the eigen-solver are serial: parallelism belongs to the designs, and one BLAS thread per
process avoids oversubscribing the cores); ``"serial"`` runs every task in the calling process
(one worker, tests, debugging); ``"dask"`` submits to a Dask cluster through
``distributed.Client(address).get_executor()`` (the ``dask`` extra), and refuses clearly when no
scheduler answers within ``timeout`` seconds.

Process-pool workers die with the run that started them, even when it is killed with SIGKILL and
cannot clean up: each worker asks the kernel for SIGKILL when its parent process (the forkserver)
dies (``prctl(PR_SET_PDEATHSIG)``), and watches the run's own process from a thread, exiting at
once when it is gone (`run_is_alive` says so to code that is about to write). A worker's result is
only ever stored by the run itself, so a stage in flight never writes after its run is gone.

Examples
--------
>>> with open_executor("serial") as (ex, what):
...     ex.submit(sum, [1, 2, 3]).result(), what
(6, 'in this process')
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager

from topofind.errors import InputError

__all__ = ["SerialExecutor", "open_executor", "run_is_alive", "EXECUTORS"]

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


_PR_SET_PDEATHSIG = 1
_WATCH_INTERVAL = 0.25  # seconds between two looks at the run's process
_run: tuple[int, str | None] | None = None  # in a worker: the run's pid and start time


def _process_start(pid: int) -> str | None:
    """The start time of process ``pid`` (field 22 of /proc/PID/stat), ``"zombie"`` for a dead
    process not yet reaped, ``None`` if there is no such process or no /proc."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            stat = fh.read().decode("ascii", "replace")
    except OSError:
        return None
    fields = stat[stat.rindex(")") + 2:].split()  # the name may hold spaces: skip past it
    return "zombie" if fields[0] in ("Z", "X") else fields[19]


def _alive(pid: int, start: str | None) -> bool:
    if os.path.isdir("/proc/self"):
        now = _process_start(pid)
        return now is not None and now != "zombie" and now == start
    try:  # no /proc: the signal-0 probe (a reused pid is not told apart)
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def run_is_alive() -> bool:
    """False in a pool worker whose run (the process that opened the pool) is gone; True
    elsewhere. Code that writes on behalf of a run checks it first.

    Examples
    --------
    >>> run_is_alive()
    True
    """
    return _run is None or _alive(*_run)


def _watch_run() -> None:
    while run_is_alive():
        time.sleep(_WATCH_INTERVAL)
    os._exit(1)  # no clean-up, no flush: nothing of a run that is gone may be written


def _start_worker(run_pid: int, run_start: str | None) -> None:
    """The pool's initializer: one BLAS thread; die with the forkserver and with the run."""
    global _run
    _single_threaded()
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the watchdog below still stops the worker
            pass
    _run = (run_pid, run_start)
    if not run_is_alive():  # the run died before this worker started
        os._exit(1)
    threading.Thread(target=_watch_run, name="topofind-run-watchdog", daemon=True).start()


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
                                   initializer=_start_worker, initargs=(os.getpid(), _process_start(os.getpid())))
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
