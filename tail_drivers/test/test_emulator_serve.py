"""emulator.serve.start: the emulator child ends with its parent, even one killed without cleanup."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PARENT = """
import sys, time
from tail_drivers.emulator import serve
proc, policy = serve.start(sys.argv[1])
print(proc.pid, policy, flush=True)
time.sleep(120)
"""


def _ended(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state in ("Z", "X")           # exited (a zombie until init reaps it)


def test_emulator_stops_when_its_parent_is_killed(tmp_path):
    link = tmp_path / "ttyTAIL"
    parent = subprocess.Popen([sys.executable, "-c", PARENT, str(link)], stdout=subprocess.PIPE, text=True)
    try:
        pid_text, policy = parent.stdout.readline().split(maxsplit=1)
        child = int(pid_text)
        assert policy.strip() == "other" and link.exists() and not _ended(child)
        time.sleep(0.5)
        assert not _ended(child)          # stepping while its parent lives
        os.kill(parent.pid, signal.SIGKILL)   # no finally, no atexit in the parent
        parent.wait(10)
        end = time.monotonic() + 10.0
        while not _ended(child) and time.monotonic() < end:
            time.sleep(0.05)
        assert _ended(child), "the emulator outlived its killed parent"
    finally:
        if parent.poll() is None:
            parent.kill()
