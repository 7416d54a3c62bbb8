"""node_support.lifetime.end_with_parent: the child gets the signal when its parent ends, even one
killed without clean-up, and at once when the parent was gone before the child asked."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

PARENT = """
import subprocess, sys, time
from tail_control.node_support.lifetime import end_with_parent
child = subprocess.Popen([sys.executable, "-c", sys.argv[1]], preexec_fn=end_with_parent(), start_new_session=True)
print(child.pid, flush=True)
time.sleep(120)
"""
# the child: reports the signal it got in a file, then ends
CHILD = """
import signal, sys, time
def on(sig, _):
    open(sys.argv[1], "w").write(signal.Signals(sig).name)
    sys.exit(0)
signal.signal(signal.SIGTERM, on)
time.sleep(120)
"""


def test_child_gets_sigterm_when_its_parent_is_killed(tmp_path):
    report = tmp_path / "signal.txt"
    child_code = CHILD.replace("sys.argv[1]", repr(str(report)))
    parent = subprocess.Popen([sys.executable, "-c", PARENT, child_code], stdout=subprocess.PIPE, text=True)
    try:
        child = int(parent.stdout.readline())
        time.sleep(0.5)
        assert not report.exists()                      # nothing while the parent lives
        os.kill(parent.pid, signal.SIGKILL)             # no finally, no atexit in the parent
        parent.wait(10)
        end = time.monotonic() + 30.0
        while not report.exists() and time.monotonic() < end:
            time.sleep(0.05)
        assert report.read_text() == "SIGTERM"
    finally:
        if parent.poll() is None:
            parent.kill()
        try:
            os.kill(child, signal.SIGKILL)
        except (ProcessLookupError, UnboundLocalError):
            pass


def test_a_parent_gone_before_the_child_asks_signals_it_at_once(monkeypatch):
    """The race the check after prctl closes: the parent ended between fork and prctl."""
    from tail_control.node_support import lifetime

    sent = []
    preexec = lifetime.end_with_parent(signal.SIGUSR1)
    monkeypatch.setattr(lifetime, "_prctl", lambda option, sig: 0)
    monkeypatch.setattr(lifetime.os, "getppid", lambda: 1)             # reparented: the parent is gone
    monkeypatch.setattr(lifetime.os, "kill", lambda pid, sig: sent.append((pid, sig)))
    preexec()
    assert sent == [(os.getpid(), signal.SIGUSR1)]
    sent.clear()
    monkeypatch.setattr(lifetime.os, "getppid", lambda: os.getpid())    # as the child of this process: no signal
    lifetime.end_with_parent(signal.SIGUSR1)()
    assert sent == []
