"""Where the designs run: the executors, and process-pool workers that die with their run."""

import doctest
import importlib
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from topofind import executors
from topofind.errors import InputError
from topofind.executors import SerialExecutor, open_executor, run_is_alive

LINUX = sys.platform.startswith("linux")


def live(pid: int) -> bool:
    """A process that runs (a zombie waiting to be reaped has stopped running)."""
    start = executors._process_start(pid)
    return start is not None and start != "zombie"


def wait_gone(pids, seconds=5.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end and any(live(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if live(p)]


def test_serial_executor_runs_in_this_process():
    with open_executor("serial") as (ex, what):
        assert ex.submit(os.getpid).result() == os.getpid() and what == "in this process"
    future = SerialExecutor().submit(int, "x")
    assert isinstance(future.exception(), ValueError)


def test_bad_arguments_are_input_errors():
    with pytest.raises(InputError, match="expected one of"):
        with open_executor("threads"):
            pass
    with pytest.raises(InputError, match="at least 1"):
        with open_executor("process", workers=0):
            pass


def test_run_is_alive_in_the_run_itself():
    assert run_is_alive()


@pytest.mark.skipif(not LINUX, reason="/proc")
def test_a_dead_or_reused_pid_is_not_the_run():
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    start = executors._process_start(child.pid)
    child.wait()
    assert not executors._alive(child.pid, start)
    me = executors._process_start(os.getpid())
    assert executors._alive(os.getpid(), me) and not executors._alive(os.getpid(), "0")


RUN = textwrap.dedent("""
    import os, sys, time
    from topofind.executors import open_executor

    with open_executor("process", workers=2) as (ex, _):
        pids = {ex.submit(time.sleep, 0.5) and ex.submit(os.getpid).result() for _ in range(8)}
        for _ in range(4):
            ex.submit(time.sleep, 120)  # stages in flight when the run is killed
        print(" ".join(map(str, sorted(pids))), flush=True)
        time.sleep(120)
""")


@pytest.mark.skipif(not LINUX, reason="prctl and /proc")
@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM"])
def test_workers_die_with_their_run(how):
    run = subprocess.Popen([sys.executable, "-c", RUN], stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        workers = [int(p) for p in run.stdout.readline().split()]
        assert workers and run.pid not in workers and all(live(p) for p in workers)
        os.kill(run.pid, getattr(signal, how))
        run.wait(timeout=30)
        assert wait_gone(workers) == []
        helpers = [int(d) for d in os.listdir("/proc") if d.isdigit() and live(int(d)) and _group(int(d)) == run.pid]
        assert wait_gone(helpers) == []  # the forkserver and the resource tracker too
    finally:
        _kill_group(run.pid)


def _group(pid: int) -> int | None:
    try:
        return os.getpgid(pid)
    except OSError:
        return None


def _kill_group(pgid: int) -> None:
    try:
        os.killpg(pgid, signal.SIGKILL)
    except OSError:
        pass


@pytest.mark.skipif(not LINUX, reason="prctl")
def test_a_worker_whose_run_is_gone_exits(monkeypatch):
    """The watchdog itself, in this process: a run pid that no longer exists makes it exit."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    code = subprocess.run(
        [sys.executable, "-c", "from topofind import executors as e; "
         f"e._start_worker({child.pid}, 'gone'); print('still here')"],
        capture_output=True, text=True, timeout=60,
    )
    assert code.returncode == 1 and "still here" not in code.stdout


def test_docstring_examples():
    result = doctest.testmod(importlib.import_module("topofind.executors"), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0
