"""SIGKILL of `topofind explore`: nothing of its process group lives on, and nothing more is
written to its cache."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from support import write_study

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc, prctl")


def group_members(pgid: int) -> list[int]:
    """The running processes of a process group (zombies, which have stopped, left out)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if int(fields[2]) == pgid and fields[0] not in ("Z", "X"):
            out.append(int(d))
    return out


def cache_state(folder: Path) -> dict:
    cache = folder / ".cache"
    return {str(p): p.stat().st_mtime_ns for p in cache.rglob("*")} if cache.exists() else {}


def test_sigkill_of_explore_leaves_no_process_and_no_cache_write(tmp_path):
    designs = [(f"d{i}", seq) for i, seq in enumerate(["", "G@(0,1)", "J@(0,1)"] * 4)]
    write_study(tmp_path, designs=designs, densify="target_length = 0.25\nquick_target_length = 0.5")
    out = tmp_path / "out"
    topofind = Path(sys.executable).with_name("topofind")
    run = subprocess.Popen([str(topofind), "explore", str(tmp_path / "study.toml"), "-o", str(out), "--workers", "2",
                            "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    try:
        end = time.monotonic() + 120
        while time.monotonic() < end and len(group_members(run.pid)) < 4 and run.poll() is None:
            time.sleep(0.1)  # the run, the resource tracker, the forkserver and a worker
        assert run.poll() is None and len(group_members(run.pid)) >= 4, "the workers never started"
        time.sleep(1.0)  # stages in flight
        os.kill(run.pid, signal.SIGKILL)
        run.wait(timeout=30)
        at_kill = cache_state(out)
        end = time.monotonic() + 5
        while time.monotonic() < end and group_members(run.pid):
            time.sleep(0.1)
        assert group_members(run.pid) == []
        time.sleep(1.0)
        assert cache_state(out) == at_kill
    finally:
        try:
            os.killpg(run.pid, signal.SIGKILL)
        except OSError:
            pass
