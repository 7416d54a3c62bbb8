"""The direct loop (read -> estimate -> control -> write on the hardware interface, no topics)
closing the USRT loop through the emulated MCU (firmware core, ESCONs, motors, cable plant) on a
pty, in lockstep: every assertion is on the emulator's clock and state, none on wall time."""
import dataclasses
import math
import threading
import time

import numpy as np
import pytest
from tail_control.references import usrt_yaw_bending
from tail_drivers.direct_loop import direct_loop
from tail_drivers.emulator.device import EmulatedMcu
from tail_drivers.hardware.config import load_driver_config
from tail_drivers.hardware.interface import HardwareState, TailHardware
from tail_drivers.hardware.links import SerialLink

BEND = math.radians(8.0)      # yaw per joint [rad]
T0, T_MOVE, T_END = 0.05, 0.3, 0.6


def test_direct_loop_bends_the_emulated_usrt_in_lockstep(tmp_path):
    """Held at t = 0 until power is on (deterministic), the loop at 1 kHz tracks the yaw bending through the
    emulated ESCONs, motors and cables: every emulated period's true z within 0.5 deg of the reference.
    The bound: the library loop on the tension-commanded plant tracks to 0.01-0.09 deg and the estimator's
    angles carry 0.1 deg rms of sensor noise, so 0.5 deg is five of those; measured 0.04-0.06 deg.  A law
    that leaves out the rotor inertia reflected onto the cables (2.2-2.8 kg each) missed by 0.12 / 0.21 /
    3.3 / 11.8 deg here, the more the shorter the control period (doc/direct_loop.md, tracking)."""
    from tail_control.control.usrt import MU
    from tail_drivers import protocol as p

    mcu = EmulatedMcu("usrt", link=tmp_path / "ttyTAIL", lockstep=True, lockstep_timeout=60.0)
    stop = threading.Event()
    truth = []
    emulator = threading.Thread(target=mcu.run_lockstep, daemon=True, args=(
        stop, lambda m: truth.append((m.steps, MU @ m.plant.q)),
        lambda m: m.steps == 0 and m.firmware.state != p.State.ACTIVE))
    emulator.start()
    config = dataclasses.replace(load_driver_config("usrt"), link_timeout=120.0, watchdog_timeout=0.2,
                                 reply_timeout=30.0)   # GIL stalls of an in-process graph: no false timeouts
    hw = TailHardware(config, SerialLink(mcu.path))
    reference = usrt_yaw_bending(BEND, T0, T_MOVE)
    try:
        # built (kernels compiled) before the link opens: a port nobody reads fills up meanwhile
        loop = direct_loop(hw, reference, control_period=1e-3, deadline_periods=None, lockstep=True)
        hw.configure()
        hw.enable()
        tensions = []

        def watch(lp, out):
            tensions.append(out.u.copy())
            if mcu.time >= T_END:
                stop.set()

        loop.run(stop, watch)
        assert hw.state is HardwareState.ACTIVE and mcu.lockstep_timeouts == 0
        # one control step per emulated period (1 kHz telemetry, 1 kHz control) from t = 0, none refused or missed
        assert loop._t0_ns == 0 and abs(loop.stats.steps - mcu.steps) <= 1 and loop.stats.refused_writes == 0
        assert loop.stats.deadline_misses == 0
        rows = [(k, zk) for k, zk in list(truth) if k * mcu.period <= T_END]   # the emulator may still step: one copy
        z = np.array([zk for _, zk in rows])
        r = np.array([reference(k * mcu.period).position for k, _ in rows])
        assert len(z) >= round(T_END / mcu.period) and np.abs(r[-1, 2:]).min() > 3 * BEND - 1e-9   # the bend was made
        err = np.abs(z - r).max(axis=0)
        assert np.all(err < math.radians(0.5)), np.degrees(err)
        # the tension law never asked a cable below T_min (the firmware then saw only currents >= 0)
        assert np.min(tensions) >= loop.safe_command(None)[0] - 1e-9
    finally:
        stop.set()
        emulator.join(5.0)
        hw.close()
        mcu.close()


def test_reference_feed_lockstep_exact_stamps_and_real_time_extrapolation():
    from tail_control.control.common import Reference
    from tail_drivers.direct_loop import ReferenceFeed

    def ref(p, v, a):
        return Reference(np.full(4, p), np.full(4, v), np.full(4, a))

    stop = threading.Event()
    lock = ReferenceFeed(lockstep=True, timeout=0.1, stop=stop)
    lock.put(2_000_000, ref(2.0, 0.0, 0.0))
    lock.put(1_000_000, ref(1.0, 0.0, 0.0))            # out of order: each sample gets its own stamp's
    assert lock(1e-3).position[0] == 1.0 and lock(2e-3).position[0] == 2.0
    waiter = threading.Thread(target=lambda: got.append(lock(3e-3)))
    got = []
    waiter.start()                                     # the loop's thread waits for the reference of 3 ms
    waiter.join(0.2)
    assert waiter.is_alive() and not got
    lock.put(3_000_000, ref(3.0, 0.0, 0.0))
    waiter.join(5.0)
    assert got[0].position[0] == 3.0
    lock.put(5_000_000, ref(5.0, 0.0, 0.0))
    assert lock(4e-3) is None                          # 4 ms was skipped: a newer one exists, no wait
    early = ReferenceFeed(lockstep=True, timeout=0.1, stop=stop, safe_until_first=True)
    assert early(0.0) is None                          # fed safely before the outer loop starts
    stop.set()
    assert lock(9e-3) is None                          # a stopping loop never waits
    # real time: the newest reference advanced with its rates: p + v dt + a dt^2 / 2, v + a dt
    rt = ReferenceFeed(lockstep=False, timeout=0.1, stop=threading.Event())
    assert rt(0.0) is None
    rt.put(1_000_000_000, ref(1.0, 2.0, 4.0))
    r = rt(1.05)
    np.testing.assert_allclose(r.position, 1.0 + 2.0 * 0.05 + 0.5 * 4.0 * 0.05**2, rtol=1e-12)
    np.testing.assert_allclose(r.velocity, 2.0 + 4.0 * 0.05, rtol=1e-12)
    assert rt(1.2) is None                             # older than the timeout: the safe command


class _Link:
    def __init__(self):
        self.waits = 0

    def wait(self, timeout):
        self.waits += 1
        time.sleep(min(timeout, 1e-3))


class _SilentHardware:
    """A powered device that sent one sample, then goes quiet (a stalled MCU or transport)."""

    def __init__(self, telemetry, config):
        self.config, self.state, self.telemetry, self.telemetry_seq = config, HardwareState.ACTIVE, telemetry, 1
        self.link, self.written, self._fresh = _Link(), [], True

    link_up = True

    def read(self):
        fresh, self._fresh = self._fresh, False
        return self.telemetry if fresh else None

    def write(self, values, generation=None):
        self.written.append((time.monotonic(), np.array(values)))
        return True


def _usrt_telemetry():
    """One USRT telemetry sample of a powered device at rest."""
    from tail_drivers import protocol as p

    motors = tuple(p.MotorTelemetry(0, 0.0, 0.0, 0.0) for _ in range(6))
    return p.Telemetry(0, 0, p.State.ACTIVE, p.Status(0), p.Fault.NONE, 0, 0, motors, (0.02,) * 12, (0.0,) * 21)


def test_real_time_reference_is_advanced_to_the_samples_integer_stamp():
    """Real time (epoch stamps of the node's clock): the loop's controller gets the feed's newest reference
    advanced by the exact integer age of the sample's stamp.  Asked in float seconds (0.24 us resolution
    at the epoch) the feed advanced it to a rounded time: in a real-time bag that reference missed the one
    of the stamp the status is published with by 1e-9 rad, the tensions by 6e-8 relative."""
    from tail_control.control.common import Reference
    from tail_drivers.direct_loop import ReferenceFeed

    stamp, age_ns = 1_797_420_420_858_242_700, 2_123_075       # a sample of a real-time bag and its age [ns]
    assert round(stamp * 1e-9 * 1e9) != stamp                  # what float seconds make of that stamp
    feed = ReferenceFeed(lockstep=False, timeout=0.1, stop=threading.Event())
    feed.put(stamp - age_ns, Reference(np.full(4, 0.1), np.full(4, 2.0), np.full(4, 40.0)))
    hw = _SilentHardware(_usrt_telemetry(), load_driver_config("usrt"))
    loop = direct_loop(hw, feed, control_period=1e-3, deadline_periods=3.0, stamp=lambda device_ns: stamp)
    given, law = [], loop.controller.step
    loop.controller.step = lambda est, ref: given.append(ref) or law(est, ref)
    sample = loop.step(hw.read())
    age = age_ns * 1e-9
    assert sample.stamp_ns == stamp and sample.output is not None and len(given) == 1
    np.testing.assert_array_equal(given[0].position, np.full(4, 0.1 + 2.0 * age + 0.5 * 40.0 * age * age))
    np.testing.assert_array_equal(given[0].velocity, np.full(4, 2.0 + 40.0 * age))


def test_missed_deadline_sends_the_safe_command_at_tmin():
    """Real time: no sample for ``deadline_periods`` control periods -> the safe command (every cable at
    T_min, as set points through the transmission) goes out, counted, and again each further window."""
    from tail_drivers.hardware.commands import MODE_CABLE_TENSION, setpoints
    from tail_drivers.transmission import load_transmission

    config = load_driver_config("usrt")
    hw = _SilentHardware(_usrt_telemetry(), config)
    loop = direct_loop(hw, usrt_yaw_bending(BEND, T0, T_MOVE), control_period=1e-3, deadline_periods=3.0)
    stop = threading.Event()
    timer = threading.Timer(0.5, stop.set)
    timer.start()
    loop.run(stop)
    st = loop.stats
    assert st.steps == 1 and st.deadline_misses >= 3 and st.safe_commands == st.deadline_misses
    safe = setpoints(load_transmission("usrt"), config.mode, MODE_CABLE_TENSION, np.full(6, loop.safe_command(None)[0]),
                     np.zeros(6))
    assert loop.safe_command(None)[0] == pytest.approx(5.0)           # T_min of usrt.yaml
    for _, values in hw.written[1:]:
        np.testing.assert_allclose(values, safe)
    # one miss per deadline window (3 ms), not per wake-up: at most 0.5 s / 3 ms of them in the 0.5 s run
    assert st.deadline_misses <= 0.5 / 3e-3 + 1 and hw.link.waits > st.deadline_misses


def test_idle_publisher_keeps_order_loses_nothing_and_waits_for_idle_time():
    from tail_drivers.direct_loop import IdlePublisher

    out = []
    pub = IdlePublisher(out.append, max_queued=4)
    for k in range(3):
        pub.add(k)
    pub(lambda: True)                        # a frame waits: nothing published
    assert out == [] and len(pub) == 3
    answers = iter([False, False, True])     # idle for two messages, then a frame arrives
    pub(lambda: next(answers))
    assert out == [0, 1] and len(pub) == 1
    for k in range(3, 9):                    # a loop kept busy: beyond 4 queued the oldest goes at once
        pub.add(k)
    assert out == [0, 1, 2, 3, 4] and len(pub) == 4
    pub.drain()
    assert out == list(range(9)) and len(pub) == 0
    with pytest.raises(ValueError, match="max_queued"):
        IdlePublisher(out.append, max_queued=-1)


class _BackToBackHardware(_SilentHardware):
    """A powered device whose next sample (1 ms later in device time) arrives as soon as the previous
    one was answered, ``n`` of them; its link's ``wait`` tells whether a sample waits."""

    def __init__(self, telemetry, config, n, events):
        super().__init__(telemetry, config)
        self.link, self.n, self.events, self.sent = self, n, events, 1

    def wait(self, timeout):
        if not self._fresh:
            time.sleep(min(timeout, 1e-3))
        return self._fresh

    def write(self, values, generation=None):
        self.events.append(("write", self.telemetry.device_time_us))
        if self.sent < self.n:
            self.telemetry = dataclasses.replace(self.telemetry, device_time_us=self.telemetry.device_time_us + 1000)
            self.sent, self._fresh = self.sent + 1, True
        return True


def test_a_sample_arriving_before_the_last_ones_are_published_is_answered_first():
    """``on_idle`` runs before each wait with the link's ``wait(0)``: the IdlePublisher publishes only
    while no sample waits, so samples that come back to back are all answered, then all published."""
    from tail_drivers.direct_loop import IdlePublisher

    events = []
    hw = _BackToBackHardware(_usrt_telemetry(), load_driver_config("usrt"), 3, events)
    loop = direct_loop(hw, usrt_yaw_bending(BEND, T0, T_MOVE), control_period=1e-3, deadline_periods=None)
    outbox = IdlePublisher(lambda sample: events.append(("publish", sample.stamp_ns // 1000)))
    stop = threading.Event()

    def on_step(lp, sample):
        outbox.add(sample)
        if lp.stats.steps == 3:
            stop.set()
    loop.run(stop, on_step, outbox)
    outbox.drain()                            # as the node does when its loop ends
    assert events == [("write", 0), ("write", 1000), ("write", 2000),
                      ("publish", 0), ("publish", 1000), ("publish", 2000)]
