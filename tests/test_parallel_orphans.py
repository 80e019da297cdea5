"""kill -9 of a process running a local pool leaves no worker behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

SCRIPT = textwrap.dedent(
    """
    import os, sys, time
    from compskill.parallel import LocalExecutor

    def job(i):
        # one write of the whole line: two workers' print() of a number and then its newline
        # can interleave on an unbuffered stdout ("12" "34" "\\n" "\\n")
        os.write(1, f"{os.getpid()}\\n".encode())
        time.sleep(120)

    if __name__ == "__main__":
        LocalExecutor(2, start_method=sys.argv[1]).map(job, range(2))
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:  # a zombie is not alive
        return f.read().split()[2] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("method", ["fork", "spawn", "forkserver"])
def test_workers_end_when_the_parent_is_killed(tmp_path, method):
    script = tmp_path / "pool.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen(
        [sys.executable, str(script), method], stdout=subprocess.PIPE, text=True
    )
    workers = [int(proc.stdout.readline()) for _ in range(2)]
    assert all(_alive(w) for w in workers)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    deadline = time.monotonic() + 20
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers), "a worker outlived its killed parent"
