"""Run the emulated MCU without ROS: ``python -m tail_drivers.emulator.serve --tail usrt --link /tmp/ttyTAIL``.

Prints the pty path and the scheduling policy (``--realtime-priority``: SCHED_FIFO, see
:mod:`tail_drivers.realtime`), then steps in real time (or lockstep) until SIGINT/SIGTERM.  The ROS node
``mcu_emulator`` does the same and adds /clock and the true base wrench; this entry point serves
benchmarks and quick tests against the bare driver library.  A step that raises switches motor power
off (the firmware's e-stop) and ends the process with its traceback and exit code 1.
"""
from __future__ import annotations

import argparse
import signal
import sys
import threading

from tail_control.node_support.heap import freeze_long_lived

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


if __name__ == "__main__":
    sys.exit(main())
