"""Child processes that end with the process that started them (Linux ``PR_SET_PDEATHSIG``).

A launcher that is killed outright (SIGKILL, a crash) runs no clean-up: children in sessions of their own
(the scenario launcher's nodes, so that Ctrl-C reaches only the launcher, which stops them in order)
would go on running, a controller among them commanding the tail with nobody watching.  Started with
``preexec_fn=end_with_parent()``, a child gets SIGTERM when its parent ends and shuts down as on Ctrl-C
(a driver powers its motors off, the recorder closes its bag).  The kernel ties the signal to the
*thread* that forked, so start children from a thread that lives as long as they should.
"""
from __future__ import annotations

import ctypes
import os
import signal
from collections.abc import Callable

PR_SET_PDEATHSIG = 1     # linux/prctl.h
# resolved here, in the parent: the forked child only calls it (no library loading between fork and exec)
_prctl = ctypes.CDLL(None, use_errno=True).prctl


def end_with_parent(sig: int = signal.SIGTERM) -> Callable[[], None]:
    """A ``subprocess.Popen`` ``preexec_fn`` for a child that gets ``sig`` when this process ends; a
    parent already gone by the time the child asks (it died right after the fork) gets the child the
    same signal at once."""
    parent = os.getpid()

    def in_child() -> None:
        if _prctl(PR_SET_PDEATHSIG, int(sig)) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
        if os.getppid() != parent:
            os.kill(os.getpid(), sig)
    return in_child
