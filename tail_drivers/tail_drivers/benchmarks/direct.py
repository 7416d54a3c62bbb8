"""Benchmark ``direct``: the direct loop (:mod:`tail_drivers.direct_loop`) and the ``direct_loop`` node
through the emulated hardware, the fastest path of the node graph (keys ``graph_*_composed``,
``direct_*`` and ``lockstep_realtime_factor_direct`` in out/bench.json).

The emulated USRT MCU runs in its own process (``python -m tail_drivers.emulator.serve``: the
firmware core, ESCONs, motors and cable plant behind a pty, its stepping thread under SCHED_FIFO
``PRIORITY`` where allowed, as a microcontroller shares its CPU with nobody); this process owns the
hardware interface and runs the library's estimator and inner loop at 1 kHz on every telemetry frame,
following the yaw-bending reference.  Variants, run alternately ``REPS`` times each (this machine's
speed swings from one run to the next), 3 s of wall time each:

* ``library``: :class:`DirectLoop` on this process's main thread, normal scheduling (emulator too);
* ``library_fifo``: the same, emulator and loop thread under SCHED_FIFO;
* ``node`` / ``node_executor``: the ``direct_loop`` lifecycle node (its hardware thread under
  SCHED_FIFO, an executor spinning the ROS side, references put in every 2 ms), publishing each
  sample's four messages from the loop's thread in its idle time (``publish_from: loop``, the node's
  default GIL switch interval) or handing them to the executor's thread (``executor``, with the
  ``EXECUTOR_SWITCH`` interval that doc/direct_loop.md gives for it); no subscriber reads them.

Figures per variant (the last ``REALTIME - SKIP`` seconds; the medians over the repetitions):

* ``direct_<variant>_hz``: control steps per wall second;
* ``direct_<variant>_latency_us_p50`` / ``_p99``: from reading a sample to its set point written to the port
  (the topic graph's figure ends at the command's arrival; here no topic is in between);
* ``direct_<variant>_miss_pct``: control steps of the wall window (one per period) that got no set point
  within one period of their sample's arrival, samples never answered counting as missed (as in the
  graph benchmark); split into ``_unproduced_pct`` (periods the emulator never stepped: its process
  starved), ``_superseded_pct`` (samples the loop never saw alone: two or more arrived at one read and
  only the newest is answered) and ``_late_pct`` (answered after more than one period);
* ``graph_loop_hz_composed``, ``graph_latency_us_p50/p99_composed``, ``graph_deadline_miss_pct_composed``:
  the ``node`` variant's (what a launched graph runs with ``--direct``);
* ``lockstep_realtime_factor_direct``: simulated seconds per wall second of the library loop with the
  emulator in lockstep (a period per answered frame), 2.2 s simulated.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from tail_control.references import usrt_yaw_bending
from tail_control.node_support.heap import freeze_long_lived

from ..direct_loop import direct_loop
from ..emulator import serve
from ..hardware.config import load_driver_config
from ..hardware.interface import TailHardware
from ..hardware.links import SerialLink
from ..realtime import fifo_priority

PERIOD = 1e-3
REALTIME = 3.0        # s of wall time
LOCKSTEP = 2.2        # s of simulated time
SKIP = 0.3            # s of start-up left out
PRIORITY = 50         # SCHED_FIFO priority of the emulator's stepping thread and of the loop thread
EXECUTOR_SWITCH = 2e-4  # [s] gil_switch_interval publishing from the executor (doc/direct_loop.md, GIL hand-offs)
REPS = 2
BEND = math.radians(10.0)
VARIANTS = ("library", "library_fifo", "node", "node_executor")


def _library(link: Path, lockstep: bool, seconds: float, priority: int):
    """The library loop on this thread; (records, wall seconds, policy)."""
    config = dataclasses.replace(load_driver_config("usrt"), link_timeout=2.0, watchdog_timeout=2.0)
    hw = TailHardware(config, SerialLink(str(link)))
    loop = direct_loop(hw, usrt_yaw_bending(BEND, 0.2, 1.0), PERIOD, record=True, lockstep=lockstep,
                       deadline_periods=None if lockstep else 3.0)     # kernels compiled before the port opens
    hw.configure()
    freeze_long_lived()     # as the direct_loop node does once configured (node_support.heap)
    hw.enable()
    stop = threading.Event()
    start = time.monotonic()

    def until(lp, sample):
        if (lp.stats.records[-1][0] if lockstep else time.monotonic() - start) >= seconds:
            stop.set()

    with fifo_priority(priority) as policy:
        loop.run(stop, until)
    wall = time.monotonic() - start
    hw.disable()
    hw.close()
    return loop.stats.records, wall, policy


def _node(link: Path, seconds: float, priority: int, publish_from: str):
    """The direct_loop node on an executor thread of its own context; (records, wall seconds)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from tail_control.node_support import bring_down, bring_up, stop_spinning

    from ..nodes.direct_loop import DirectLoopNode

    switch = sys.getswitchinterval()     # the node sets its own (gil_switch_interval), process-wide
    context = rclpy.Context()
    rclpy.init(context=context)
    node = DirectLoopNode(context=context, parameter_overrides=[
        Parameter("tail", value="usrt"), Parameter("port", value=str(link)), Parameter("control_period", value=PERIOD),
        Parameter("realtime_priority", value=priority), Parameter("publish_from", value=publish_from),
        Parameter("link_timeout", value=2.0), Parameter("watchdog_timeout", value=2.0),
        *([Parameter("gil_switch_interval", value=EXECUTOR_SWITCH)] if publish_from == "executor" else [])])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin, daemon=True)
    try:
        node.record = True
        reference = usrt_yaw_bending(BEND, 0.2, 1.0)
        node.trigger_configure()
        feed = node.feed     # references put in as the subscription would, every 2 ms (an outer loop at 500 Hz)
        spin.start()
        bring_up(node)
        start = time.monotonic()
        while time.monotonic() - start < seconds:        # real time: the newest reference, advanced
            now = node.get_clock().now().nanoseconds
            feed.put(now, reference((time.monotonic() - start)))
            time.sleep(0.002)
        wall = time.monotonic() - start
        records = list(node.loop.stats.records)
        bring_down(node)
    finally:
        stop_spinning(executor, spin, [node], context)
        sys.setswitchinterval(switch)
    return records, wall


def figures(records) -> dict:
    """hz, latency p50/p99 [us], miss % and its split (module doc) of a real-time run's records."""
    rec = np.array([r[:3] for r in records])
    window = rec[rec[:, 1] >= rec[0, 1] + SKIP]
    latency = (window[:, 2] - window[:, 1]) * 1e6
    span = window[-1, 1] - window[0, 1]
    periods = span / PERIOD + 1
    sampled = (window[-1, 0] - window[0, 0]) / PERIOD + 1          # periods the emulator stepped (device time)
    late = np.count_nonzero(latency > PERIOD * 1e6)
    return {"hz": len(window) / span, "latency_us_p50": float(np.percentile(latency, 50)),
            "latency_us_p99": float(np.percentile(latency, 99)),
            "miss_pct": float(max(0.0, 100.0 * (1.0 - (len(window) - late) / periods))),
            "unproduced_pct": float(max(0.0, 100.0 * (periods - sampled) / periods)),
            "superseded_pct": float(100.0 * (sampled - len(window)) / periods),
            "late_pct": float(100.0 * late / periods)}


def run() -> dict:
    out, results = {}, {v: [] for v in VARIANTS}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(REPS):
            for variant in VARIANTS:
                priority = 0 if variant == "library" else PRIORITY
                link = Path(tmp) / f"tty_{variant}_{rep}"
                emulator, _ = serve.start(link, priority=priority)
                try:
                    if variant.startswith("library"):
                        records, _, policy = _library(link, False, REALTIME, priority)
                        out[f"direct_{variant}_policy"] = policy
                    else:
                        records, _ = _node(link, REALTIME, priority, "executor" if variant.endswith("executor")
                                           else "loop")
                finally:
                    emulator.terminate()
                    emulator.wait(10)
                results[variant].append(figures(records))
        link = Path(tmp) / "tty_lockstep"
        emulator, _ = serve.start(link, lockstep=True)
        try:
            records, wall, _ = _library(link, True, LOCKSTEP, 0)
        finally:
            emulator.terminate()
            emulator.wait(10)
        out["lockstep_realtime_factor_direct"] = records[-1][0] / wall
    for variant, runs in results.items():
        for key in runs[0]:
            out[f"direct_{variant}_{key}"] = float(np.median([r[key] for r in runs]))
    node = {k: out[f"direct_node_{k}"] for k in ("hz", "latency_us_p50", "latency_us_p99", "miss_pct")}
    out.update(graph_loop_hz_composed=node["hz"], graph_latency_us_p50_composed=node["latency_us_p50"],
               graph_latency_us_p99_composed=node["latency_us_p99"], graph_deadline_miss_pct_composed=node["miss_pct"])
    out["direct_load_average_1min"] = os.getloadavg()[0]
    return out


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key}: {value:.6g}" if isinstance(value, float) else f"{key}: {value}")
