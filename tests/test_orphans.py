"""Worker processes die with their parent (issue 25): a parent killed with SIGKILL while its
workers run leaves none of them behind, for the search's local and dask executors and for the report
planner's pool. The parent is a real process started here; the workers are found by pid."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX process model")

#: The parent: opens a pool of two workers, parks one task on each (the task writes its pid, then
#: sleeps far longer than the test), prints the resource tracker's pid and waits to be killed.
PARENT = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path

    def park(path):
        Path(path).write_text(str(os.getpid()))
        time.sleep(600)

    if __name__ == "__main__":
        which, marks = sys.argv[1], sys.argv[2:]
        if which == "local":
            from attsync_verify.search.executors import LocalExecutor
            pool = LocalExecutor(2)
        elif which == "dask":
            from attsync_verify.search.executors import DaskExecutor
            pool = DaskExecutor(2)
        else:
            import multiprocessing as mp
            from attsync_verify.ledger.planner import _open_pool
            ctx = mp.get_context("spawn")
            pool = _open_pool(2, ctx, ctx.Queue())
        futures = [pool.submit(park, m) for m in marks]
        from multiprocessing import resource_tracker
        print(getattr(resource_tracker._resource_tracker, "_pid", None) or "", flush=True)
        time.sleep(600)
""")


def _alive(pid: int) -> bool:
    """The process exists and is not a zombie (a zombie has ended; only its entry is left)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        return state != "Z"
    except FileNotFoundError:
        return False
    except OSError:  # no /proc: ask the kernel
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True


@pytest.mark.parametrize("which", ["local", "planner", pytest.param("dask", marks=pytest.mark.skipif(
    importlib.util.find_spec("distributed") is None, reason="dask.distributed is optional"))])
def test_workers_do_not_outlive_a_killed_parent(tmp_path, which):
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    marks = [tmp_path / f"worker{i}.pid" for i in range(2)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    parent = subprocess.Popen([sys.executable, str(script), which, *map(str, marks)], cwd=tmp_path, env=env,
                              stdout=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 180
        while not all(m.exists() and m.read_text() for m in marks):
            assert parent.poll() is None, "the parent ended before its workers started"
            assert time.monotonic() < deadline, "the workers did not start"
            time.sleep(0.2)
        workers = [int(m.read_text()) for m in marks]
        assert len(set(workers)) == 2 and all(_alive(p) for p in workers)
        line = parent.stdout.readline().strip() if parent.stdout else ""
        tracker = [int(line)] if line.isdigit() else []
    except BaseException:
        parent.kill()
        raise
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=30)
    deadline = time.monotonic() + 30
    while any(_alive(p) for p in workers + tracker) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = [p for p in workers + tracker if _alive(p)]
    for p in left:  # do not leave them behind for the rest of the suite
        os.kill(p, signal.SIGKILL)
    assert left == [], f"processes outlived their killed parent: {left} (workers {workers}, tracker {tracker})"
