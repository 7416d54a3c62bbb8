"""Run the emulated MCU without ROS: ``python -m tail_drivers.emulator.serve --tail usrt --link /tmp/ttyTAIL``.

Prints the pty path and the scheduling policy (``--realtime-priority``: SCHED_FIFO, see
:mod:`tail_drivers.realtime`), then steps in real time (or lockstep) until SIGINT/SIGTERM.  The ROS node
``mcu_emulator`` does the same and adds /clock and the true base wrench; this entry point serves
benchmarks and quick tests against the bare driver library.  A step that raises switches motor power
off (the firmware's e-stop) and ends the process with its traceback and exit code 1.

:func:`start` runs it as a child process that ends with its parent
(:func:`tail_control.node_support.lifetime.end_with_parent`): a
benchmark killed by a signal that skips its ``finally`` (SIGTERM, SIGKILL) leaves no emulator stepping
on behind it (one such orphan took 40 % of a core from every later benchmark of a session).
"""
from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import threading
from pathlib import Path

from tail_control.node_support.heap import freeze_long_lived
from tail_control.node_support.lifetime import end_with_parent

from ..realtime import MAX_PRIORITY, set_fifo_priority


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tail", choices=("r3rt", "usrt"), default="usrt")
    parser.add_argument("--link", default=None, help="symlink kept pointing at the pty")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--lockstep", action="store_true")
    parser.add_argument("--realtime-priority", type=int, default=0,
                        help="SCHED_FIFO priority of the stepping thread (1..99; 0: normal scheduling)")
    args = parser.parse_args(argv)
    if not 0 <= args.realtime_priority <= MAX_PRIORITY:
        parser.error(f"--realtime-priority must be 0..{MAX_PRIORITY}, got {args.realtime_priority}")
    from .device import EmulatedMcu        # the plant's kernels load here: after the arguments are checked
    mcu = EmulatedMcu(args.tail, link=args.link, seed=args.seed, lockstep=args.lockstep)
    freeze_long_lived()            # no full collector pass over the warm process during the steps
    policy = set_fifo_priority(args.realtime_priority)     # after the kernels are warm
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    print(f"emulated {args.tail} MCU on {mcu.pty.path}" + (f" (link {mcu.path})" if args.link else "")
          + f", scheduling {policy}", flush=True)
    try:
        (mcu.run_lockstep if args.lockstep else mcu.run_realtime)(stop)
    except Exception:
        mcu.emergency_stop()          # motor power off before the traceback ends the process (exit 1)
        raise
    finally:
        mcu.close()
    print(f"stopped after {mcu.steps} steps ({mcu.time:.3f} s emulated), lockstep timeouts "
          f"{mcu.lockstep_timeouts}", flush=True)
    return 0


def start(link: Path, tail: str = "usrt", priority: int = 0, lockstep: bool = False) -> tuple[subprocess.Popen, str]:
    """This module's emulator as a child process serving ``link``, once its pty exists (kernels warm);
    returns the process and the scheduling policy it printed.  RuntimeError with its output if it did not
    start."""
    cmd = [sys.executable, "-m", "tail_drivers.emulator.serve", "--tail", tail, "--link", str(link),
           "--realtime-priority", str(priority), *(["--lockstep"] if lockstep else [])]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, preexec_fn=end_with_parent())
    line = proc.stdout.readline()          # printed once the kernels are warm and the pty exists
    if not Path(link).exists():
        proc.kill()
        raise RuntimeError(f"emulator did not start: {line!r}")
    return proc, line.rsplit("scheduling ", 1)[-1].strip()


if __name__ == "__main__":
    sys.exit(main())
