"""Job pools: a worker ends when the process that started it is killed outright."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = '''
import os, sys, time
from pathlib import Path
from jellymission.runs import run_jobs

def job(k):
    Path(sys.argv[1], f"worker-{k}").write_text(str(os.getpid()))
    time.sleep(120)

if __name__ == "__main__":
    run_jobs(job, [0, 1], lambda result: None, workers=2)
'''


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_workers_end_with_a_parent_killed_outright(tmp_path):
    script = tmp_path / "pool.py"
    script.write_text(SCRIPT)
    parent = subprocess.Popen([sys.executable, str(script), str(tmp_path)], env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(tmp_path.glob("worker-*"))) < 2:
        time.sleep(0.1)
    pids = [int(p.read_text()) for p in tmp_path.glob("worker-*")]
    assert len(pids) == 2 and all(alive(pid) for pid in pids)
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and any(alive(pid) for pid in pids):
        time.sleep(0.2)
    assert not any(alive(pid) for pid in pids), "a worker outlived its parent"


def test_a_resumed_jobs_bar_starts_at_what_was_done_before(capsys):
    """The command line's progress bar opens at the runs an earlier, stopped invocation finished (run_jobs
    reports them first), not at nothing."""
    from jellymission.cli import _progress_bar

    update = _progress_bar("evaluate", True, "run")
    update(5, 15)
    assert "5/15" in capsys.readouterr().err
    update(15, 15)
