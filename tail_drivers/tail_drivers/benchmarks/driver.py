"""Driver round trip through the pty and the emulated MCU at 1 kHz (keys ``driver_*`` in out/bench.json).

The emulator runs in its own process (``python -m tail_drivers.emulator.serve``, real time, USRT,
the heavier tail); this process owns a :class:`TailHardware` on the pty, as the driver node's I/O
thread does.  Both run under SCHED_FIFO (``PRIORITY``, :mod:`tail_drivers.realtime`) when the
kernel permits: the emulator stands in for a dedicated microcontroller and the reading thread for
a real-time driver thread; ``driver_sched_fifo`` says whether they did (1) or not (0).  Three
runs alternate in one emulator session, 10 s each (the throughput run 4 s) in ``SEGMENTS`` slices
(the machine's speed swings, so the runs are compared side by side):

* ``driver_*``: CONFIGURE option REPLY_TELEMETRY (protocol.md), the PC answering every periodic
  1 kHz telemetry frame with a set point; the firmware confirms each applied set point at once,
  so the round trip is the transport's;
* ``driver_periodic_*``: the same without the option: the firmware reports a set point only in
  its next periodic telemetry, so the round trip is up to one period plus the transport;
* ``driver_frames_per_s``: the throughput run: REPLY_TELEMETRY, one set point in flight, the next
  sent as soon as the reply to the previous one arrives (plus the periodic telemetry): every
  telemetry frame received per second, so the sustained frame rate the driver, the pty and the
  firmware carry together; the target (>= 1000 frames/s) asks for the headroom a 1 kHz loop needs.

Figures per 1 kHz configuration:

* ``roundtrip_us_p50`` / ``_p99``: from writing a set point to receiving the telemetry frame whose
  ``applied_seq`` names it;
* ``telemetry_per_s``: periodic telemetry frames received per second.  At 1 kHz it cannot exceed
  1000 (+1 at a window's edge); below 1000 it shows a device or a reader that fell behind;
* ``lost_frames``: telemetry sequence numbers skipped + frames dropped by the PC's decoder + frames
  the device dropped or refused (its ``rx_bad_frames`` and ``rejected_commands``) + set points
  neither reported applied nor replaced (the last 5 of a slice, still in flight, excluded);
* ``superseded_setpoints``: set points the device applied and replaced by the next one before any
  telemetry named them (two within one telemetry period: the answer to frame k arrived after frame
  k+1 was sent).  Not lost, but they have no measured round trip.
"""
from __future__ import annotations

import dataclasses
import os
import tempfile
import time
from collections import deque
from pathlib import Path

import numpy as np

from tail_control.node_support.heap import freeze_long_lived

from ..emulator import serve
from ..hardware.config import load_driver_config
from ..hardware.interface import TailHardware
from ..hardware.links import SerialLink
from ..realtime import fifo_priority

DURATION = 10.0      # s per 1 kHz configuration
FLOOD_DURATION = 4.0  # s of the throughput run
SEGMENTS = 4         # alternating slices per configuration
IN_FLIGHT = 5        # set points of a slice still unanswered when it ends
PRIORITY = 20        # SCHED_FIFO priority of the emulator and of the reading thread


@dataclasses.dataclass
class _Tally:
    roundtrip: list = dataclasses.field(default_factory=list)
    seconds: float = 0.0
    frames: int = 0
    lost: int = 0
    superseded: int = 0

    def figures(self, prefix: str) -> dict:
        rt = np.asarray(self.roundtrip) * 1e6
        return {f"{prefix}_roundtrip_us_p50": float(np.percentile(rt, 50)),
                f"{prefix}_roundtrip_us_p99": float(np.percentile(rt, 99)),
                f"{prefix}_telemetry_per_s": self.frames / self.seconds,
                f"{prefix}_lost_frames": float(self.lost),
                f"{prefix}_superseded_setpoints": float(self.superseded)}


def _slice(link: Path, reply: bool, seconds: float, tally: _Tally, flood: bool = False) -> None:
    """Configure (with or without REPLY_TELEMETRY), enable, answer every periodic frame for ``seconds``;
    ``flood``: answer every reply as well, with one set point in flight (the throughput run)."""
    # generous link timeout and watchdog: on a shared machine a starved process must show up
    # in the figures (late and lost frames), not end the run
    config = dataclasses.replace(load_driver_config("usrt"), link_timeout=2.0, watchdog_timeout=2.0,
                                 reply_telemetry=reply)
    hw = TailHardware(config, SerialLink(str(link)))
    hw.configure()
    hw.enable()
    values = np.full(6, 0.2)                     # 0.2 A: cables taut, tail at rest
    hw.stats.roundtrip = deque(maxlen=None)      # keep every sample of the run
    device0 = hw.telemetry
    start = time.monotonic()
    st = hw.stats
    while time.monotonic() - start < seconds:
        hw.link.wait(0.01)
        replies = st.reply_frames
        sample = hw.read()
        if flood:
            in_flight = st.setpoints_sent - st.setpoints_reported - st.setpoints_superseded
            if st.reply_frames != replies or (sample is not None and in_flight == 0):
                hw.write(values)
        elif sample is not None:
            hw.write(values)
    elapsed = time.monotonic() - start
    if not hw.link_up:
        raise RuntimeError(f"driver benchmark: {hw.stats.last_error}")
    counters, device1 = hw.link.counters, hw.telemetry
    hw.disable()
    hw.close()
    device = 0
    if device0 is not None:
        device = ((device1.rx_bad_frames - device0.rx_bad_frames) % (1 << 16)
                  + (device1.rejected_commands - device0.rejected_commands) % (1 << 16))
    unconfirmed = max(0, st.setpoints_sent - st.setpoints_reported - st.setpoints_superseded - IN_FLIGHT)
    tally.roundtrip += list(st.roundtrip)
    tally.seconds += elapsed
    tally.frames += st.telemetry_frames + (st.reply_frames if flood else 0)
    tally.lost += counters.frames_missed + counters.dropped + device + unconfirmed
    tally.superseded += st.setpoints_superseded


def run() -> dict:
    reply, periodic, flood = _Tally(), _Tally(), _Tally()
    with tempfile.TemporaryDirectory() as tmp:
        link = Path(tmp) / "ttyTAIL"
        emulator, emulator_policy = serve.start(link, priority=PRIORITY)   # before this thread's priority
        freeze_long_lived()     # as the driver node does once configured (node_support.heap)
        try:
            with fifo_priority(PRIORITY) as policy:
                for _ in range(SEGMENTS):
                    _slice(link, False, DURATION / SEGMENTS, periodic)
                    _slice(link, True, DURATION / SEGMENTS, reply)
                    _slice(link, True, FLOOD_DURATION / SEGMENTS, flood, flood=True)
        finally:
            emulator.terminate()
            emulator.wait(10)
    fifo = policy.startswith("fifo") and emulator_policy.startswith("fifo")
    throughput = flood.figures("driver_flood")     # its frame count includes the replies
    return {**reply.figures("driver"), **periodic.figures("driver_periodic"),
            "driver_frames_per_s": throughput.pop("driver_flood_telemetry_per_s"), **throughput,
            "driver_sched_fifo": float(fifo),
            "driver_load_average_1min": os.getloadavg()[0]}


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    for key, value in run().items():
        print(f"{key}: {value:.6g}")
