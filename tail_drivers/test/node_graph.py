"""Helpers of the driver tests: wait for a condition; spin an emulator, a driver and probes composed."""
from __future__ import annotations

import os
import threading
import time
from contextlib import contextmanager

from rclpy.executors import MultiThreadedExecutor
from tail_control.node_support import bring_down, stop_spinning


def private_domain() -> int:
    """A DDS domain apart from the process's ROS_DOMAIN_ID: the graph tests of tests/ record every
    topic of their domain, and these in-process nodes must neither show up there nor hear a graph's
    commands.  The top conftest.py claims it for this process (TAIL_PRIVATE_DOMAIN, locked, so no other
    test process has it); without that conftest, a domain derived from ROS_DOMAIN_ID."""
    claimed = os.environ.get("TAIL_PRIVATE_DOMAIN")
    if claimed:
        return int(claimed)
    base = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    return (base + 50) % 100 + 1


def power_on(port, config, between=None, pause: float = 0.01, encoder=None):
    """A driver's bring-up written to an emulator's pty by hand: HELLO, ``config``'s CONFIGURE, ENABLE,
    each flushed, ``pause`` s apart, ``between()`` after each (e.g. ``mcu.step`` for a hand-stepped MCU).
    Returns the frame encoder (numbering goes on from it: the core drops frames not newer than the last)."""
    from tail_drivers import protocol as p
    encoder = p.FrameEncoder() if encoder is None else encoder
    for message in (p.HelloRequest(), config.configure_message(), p.Enable()):
        port.write(encoder.encode(message))
        port.flush()
        time.sleep(pause)
        if between is not None:
            between()
    return encoder


def until(condition, seconds: float = 10.0, poll: float = 0.005) -> bool:
    """Poll ``condition`` until it holds or ``seconds`` of wall time passed; its last value."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(poll)
    return bool(condition())


@contextmanager
def composed(emulator, driver, *others):
    """Spin the nodes on one multi-threaded executor; on exit bring the driver down (its safe
    command), stop the emulator, destroy every node and shut rclpy down."""
    nodes = (emulator, driver, *others)
    executor = MultiThreadedExecutor(num_threads=4)
    for n in nodes:
        executor.add_node(n)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        yield
    finally:
        bring_down(driver)
        emulator.safe_stop()
        stop_spinning(executor, spin, nodes)
