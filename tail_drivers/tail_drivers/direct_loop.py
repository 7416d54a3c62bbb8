"""The fastest control path: one thread owns the tail's hardware interface and runs
read -> estimate -> control -> write for every telemetry sample, with no topic in the loop.

rclpy has no intra-process transport, so every topic hop of the node graph (driver -> estimator
-> inner loop -> driver) is a DDS round of serialization and wake-ups; on two shared cores they
cost milliseconds per control step.  As ros2_control's controller manager runs read -> update ->
write on its own thread, :class:`DirectLoop` runs the library's estimator and inner-loop
controller (``tail_control``) on the frames a :class:`~.hardware.interface.TailHardware` reads,
and writes the set points (``hardware.commands.setpoints``: cable tensions through the
transmission) straight back.  The MCU's telemetry clock paces the loop: each frame is answered
at once; a frame that does not come within ``deadline_periods`` control periods of the last one
is a missed deadline, answered with the safe command (``tail_control.control.safe``, at the newest
estimate: USRT every cable at T_min, R3RT the gravity hold) and counted (real time;
``deadline_periods=None`` in lockstep, where wall time means nothing and the emulator waits for each
answer).  A caller that publishes (estimate, status,
command topics; references in) does so from the ``on_step`` callback, from ``on_idle`` (called before
each wait for a frame: :class:`IdlePublisher` publishes there while no frame is waiting, so a sample
that arrives meanwhile is answered first) or from another thread (the ``direct_loop`` node,
:mod:`.nodes.direct_loop`).

Decimation (:func:`tail_control.node_support.timing.acts_on`): a control period longer than the
telemetry period acts on every n-th sample; the samples in between are answered with the last set
point again (a lockstep emulator waits for an answer to every frame, and the firmware watchdog
sees a live controller).

Time: a sample's stamp is given by ``stamp(device_ns)`` from its device time (the MCU clock,
unwrapped, integer ns); by default the device time since the loop's first frame, so the reference
``reference(t)`` starts with the loop, in real time and in lockstep alike (a lockstep emulator's
clock is the simulated time).  ``reference(t)`` may return None (no usable reference yet, or a
stale one): the sample is then answered with the safe command and ``on_step`` gets ``None``.

Locking: with ``lock`` given, every call on the hardware interface (read, write) holds it, and
nothing else does (waiting for a reference, the estimator and the control law run outside it),
so another thread (a service: enable, e-stop) is never kept waiting longer than one read or write.
"""
from __future__ import annotations

import collections
import contextlib
import functools
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from tail_control.control.common import Reference
from tail_control.control.safe import safe_command
from tail_control.node_support.timing import acts_on

from .hardware.commands import MODE_CABLE_TENSION, setpoints
from .hardware.interface import HardwareState, TailHardware
from .hardware.readings import DeviceTime, raw_frame


@dataclass
class LoopStats:
    """What the loop counted (per step records are kept when ``record`` is set)."""

    steps: int = 0
    deadline_misses: int = 0
    safe_commands: int = 0                     #: safe commands written (missed deadline or no reference)
    no_reference: int = 0                      #: control samples answered safely for want of a reference
    held_answers: int = 0                      #: decimated samples answered with the last set point
    refused_writes: int = 0
    worst_compute: float = 0.0                 #: [s] estimate + control law + set points, worst step
    #: per step: (sample time [s], frame read [monotonic s], set point written [monotonic s], status)
    records: list = field(default_factory=list, repr=False)


@dataclass(frozen=True)
class Sample:
    """One control sample as the loop saw it (what a node publishes): ``stamp_ns`` its stamp,
    ``frame`` the library's raw frame, ``estimate``, ``output`` (None: the safe command ``u`` went
    out), ``u`` the inputs sent, ``compute`` [s] estimate + control law."""

    stamp_ns: int
    frame: object
    estimate: object
    output: object
    u: np.ndarray
    compute: float


class DirectLoop:
    """read -> estimate -> control -> write on one :class:`TailHardware` (module doc).

    ``estimate(frame) -> StateEstimate`` (the library estimator's ``update``), ``controller.step(
    estimate, reference) -> ControlOutput`` (``R3rtController``/``UsrtController``), ``reference(t)
    -> Reference | None``, ``safe_command(q)`` the inputs sent when there is no law to follow (a missed
    deadline, no reference) at the newest joint angles q (None: none yet), ``speed_per_volt`` the ESCON
    speed-monitor scaling (the friction offset's direction), ``control_period`` [s],
    ``lockstep``: decimate on exact stamps (``stamp % period == 0``) instead of elapsed device time.
    """

    def __init__(self, hw: TailHardware, transmission, estimate: Callable, controller,
                 reference: Callable[[float], Reference | None], safe_command, speed_per_volt: float,
                 control_period: float, deadline_periods: float | None = 3.0, record: bool = False,
                 stamp: Callable[[int], int] | None = None, lockstep: bool = False, lock=None):
        if control_period <= 0 or (deadline_periods is not None and deadline_periods <= 0):
            raise ValueError(f"DirectLoop: control_period and deadline_periods must be > 0, got "
                             f"{control_period}, {deadline_periods}")
        self.hw, self.transmission, self.estimate, self.controller = hw, transmission, estimate, controller
        self.reference, self.safe_command = reference, safe_command
        self.speed_per_volt = float(speed_per_volt)
        self.control_period, self.deadline_periods = float(control_period), deadline_periods
        self.record, self.lockstep = record, lockstep
        self.lock = lock if lock is not None else contextlib.nullcontext()
        self.stats = LoopStats()
        self.last: Sample | None = None          #: the newest control sample
        self._device_time = DeviceTime()
        self._stamp = stamp
        self._t0_ns: int | None = None
        self._last_ns: int | None = None
        self._held: np.ndarray | None = None     # the last set points written (decimated samples)
        self._period_ns = round(control_period * 1e9)
        self._sample_ns = round(1e9 / hw.config.telemetry_rate)

    def _inputs_to_setpoints(self, u, telemetry) -> np.ndarray:
        speed = np.array([m.speed_V for m in telemetry.motors]) * self.speed_per_volt
        return setpoints(self.transmission, self.hw.config.mode, MODE_CABLE_TENSION, u, speed)

    def _write(self, values) -> None:
        with self.lock:
            ok = self.hw.write(values)
        if not ok:
            self.stats.refused_writes += 1

    def step(self, telemetry, read_at: float | None = None) -> Sample | None:
        """One control step on ``telemetry`` (a sample read from the hardware); returns the Sample,
        or None when the sample falls between control steps (answered with the last set point)."""
        device_ns = self._device_time(telemetry.device_time_us)
        if self._t0_ns is None:
            self._t0_ns = device_ns
        stamp_ns = device_ns - self._t0_ns if self._stamp is None else self._stamp(device_ns)
        decimate_on = stamp_ns if self.lockstep else device_ns
        if not acts_on(decimate_on, self._last_ns, self._period_ns, self.lockstep, self._sample_ns):
            if self._held is not None:
                self._write(self._held)
                self.stats.held_answers += 1
            return None
        self._last_ns = decimate_on
        # seconds as a subscriber's stamp_to_seconds makes them of the published stamp (sec + nanosec 1e-9): the
        # controller integrates over the estimates' stamps, and a replay from the bag must see the same floats
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        t = sec + nanosec * 1e-9
        hw, st = self.hw, self.stats
        frame = raw_frame(hw.config.tail, telemetry, t, hw.telemetry_seq or 0)
        # a feed is asked by the integer stamp: t in float seconds of the epoch (real time) keeps 0.24 us only,
        # and a reference advanced to a rounded time is not the one of the stamp the sample is published with
        ref = self.reference.at(stamp_ns) if isinstance(self.reference, ReferenceFeed) else self.reference(t)
        start = time.perf_counter()
        est = self.estimate(frame)
        if ref is None:
            out, u = None, self.safe_command(est.q)
            st.no_reference += 1
            st.safe_commands += 1
        else:
            out = self.controller.step(est, ref)
            u = out.u
        values = self._inputs_to_setpoints(u, telemetry)
        compute = time.perf_counter() - start
        st.worst_compute = max(st.worst_compute, compute)
        self._write(values)
        self._held = values
        st.steps += 1
        self.last = Sample(stamp_ns, frame, est, out, u, compute)
        if self.record:
            st.records.append((t, read_at if read_at is not None else time.monotonic(), time.monotonic(),
                               None if out is None else out.status))
        return self.last

    def _missed(self) -> None:
        st = self.stats
        st.deadline_misses += 1
        hw = self.hw
        with self.lock:
            if hw.state is HardwareState.ACTIVE and hw.telemetry is not None:
                u = self.safe_command(None if self.last is None else self.last.estimate.q)
                hw.write(self._inputs_to_setpoints(u, hw.telemetry))
                st.safe_commands += 1

    def run(self, stop: threading.Event, on_step: Callable | None = None,
            on_idle: Callable | None = None) -> None:
        """Answer every sample until ``stop`` is set or the link goes down; ``on_step(loop, sample)``
        after each control step; ``on_idle(waiting)`` before each wait for a frame, ``waiting()``
        telling whether one is there already (the link's ``wait(0)``)."""
        hw = self.hw
        window = None if self.deadline_periods is None else self.deadline_periods * self.control_period
        deadline = None if window is None else time.monotonic() + window
        waiting = functools.partial(hw.link.wait, 0.0)
        while not stop.is_set():
            if on_idle is not None:
                on_idle(waiting)
            hw.link.wait(0.05 if deadline is None else max(0.0, min(deadline - time.monotonic(), 0.05)))
            with self.lock:
                telemetry = hw.read()
                up = hw.link_up
            now = time.monotonic()
            if telemetry is not None:
                deadline = None if window is None else now + window
                sample = self.step(telemetry, now)
                if sample is not None and on_step is not None:
                    on_step(self, sample)
            elif deadline is not None and now >= deadline:
                self._missed()
                deadline = now + window
            if not up:
                return


class IdlePublisher:
    """Publishing in a :class:`DirectLoop`'s idle time (its ``on_idle``): samples are queued by
    :meth:`add` (from ``on_step``) and ``publish(sample)`` is called for each, oldest first, while
    ``waiting()`` says no frame is there, so a sample that arrived meanwhile is answered before the
    rest is published; none is dropped: with more than ``max_queued`` queued (a loop kept busy) the
    oldest is published at once, and :meth:`drain` publishes what is left (the loop has ended)."""

    def __init__(self, publish: Callable, max_queued: int = 4):
        if max_queued < 0:
            raise ValueError(f"IdlePublisher: max_queued must be >= 0, got {max_queued}")
        self.publish, self.max_queued = publish, int(max_queued)
        self._queue = collections.deque()

    def __len__(self) -> int:
        return len(self._queue)

    def add(self, sample) -> None:
        self._queue.append(sample)
        while len(self._queue) > self.max_queued:
            self.publish(self._queue.popleft())

    def __call__(self, waiting: Callable[[], bool]) -> None:
        q = self._queue
        while q and not waiting():
            self.publish(q.popleft())

    def drain(self) -> None:
        self(lambda: False)


class ReferenceFeed:
    """References arriving on another thread (a subscription), as a DirectLoop's ``reference(t)``.

    Lockstep (``lockstep``): the sample stamped t gets the reference stamped exactly t; the loop's
    thread waits for it (the outer loop computes it on the same /clock tick), unless a newer
    reference is already there (t's was lost: None, the safe command) or ``stop`` is set; with
    ``safe_until_first`` a sample before the first reference gets None at once (the emulator is fed
    the safe command until the outer loop starts).  Real time: the newest reference, advanced with
    its rates to the sample's time (as the inner_loop node does), or None when there is none or it is
    older than ``timeout`` [s] (the safe command).
    """

    def __init__(self, lockstep: bool, timeout: float, stop: threading.Event, safe_until_first: bool = False):
        self.lockstep, self.stop, self.safe_until_first = lockstep, stop, safe_until_first
        self._timeout_ns = round(timeout * 1e9)
        self._cond = threading.Condition()
        self._refs: dict[int, Reference] = {}
        self._latest: tuple[int, Reference] | None = None

    def put(self, stamp_ns: int, ref: Reference) -> None:
        with self._cond:
            if self.lockstep:
                self._refs[stamp_ns] = ref
            if self._latest is None or stamp_ns >= self._latest[0]:
                self._latest = (stamp_ns, ref)
            self._cond.notify_all()

    def __call__(self, t: float) -> Reference | None:
        """The reference of the sample at ``t`` [s]: :meth:`at` ``round(t * 1e9)`` (exact for small t only)."""
        return self.at(round(t * 1e9))

    def at(self, stamp: int) -> Reference | None:
        """The reference of the sample stamped ``stamp`` [ns] (the class doc; DirectLoop asks this)."""
        with self._cond:
            if not self.lockstep:
                if self._latest is None or stamp - self._latest[0] > self._timeout_ns:
                    return None
                age, r = (stamp - self._latest[0]) * 1e-9, self._latest[1]
                return Reference(r.position + r.velocity * age + 0.5 * r.acceleration * age * age,
                                 r.velocity + r.acceleration * age, r.acceleration)
            if self._latest is None and self.safe_until_first:
                return None
            while stamp not in self._refs:
                if self.stop.is_set() or (self._latest is not None and self._latest[0] > stamp):
                    return None
                self._cond.wait(0.05)
            ref = self._refs.pop(stamp)
            for old in [s for s in self._refs if s < stamp]:
                del self._refs[old]
            return ref


@dataclass(frozen=True)
class LoopParts:
    """What a DirectLoop computes with, built for one tail (:func:`loop_parts`)."""

    model: object
    transmission: object
    estimate: Callable
    controller: object
    safe_command: Callable      #: q -> the tail's safe command at the joint angles q (control.safe)
    speed_per_volt: float


def loop_parts(tail: str, model, control, sensors, escon, method: str = "exact") -> LoopParts:
    """The estimator, controller, transmission and safe command of ``tail`` for ``model``, the
    control parameters ``control`` (its ``control_period`` is the loop's), the tail's sensor
    parameters ``sensors`` and the ESCON scaling ``escon`` (the R3RT sensor parameters' ESCON
    fields); every numba kernel is compiled here on a synthetic step, never on a loop's first sample.
    The controller carries the motors' rotor inertia on its law's coordinates (``actuator_mass`` of
    :class:`~tail_control.control.usrt.UsrtController` and :class:`~tail_control.control.r3rt.R3rtController`:
    :func:`~.transmission.reflected_inertia`), which the inputs made through the gears must also
    accelerate (doc/direct_loop.md, tracking)."""
    from tail_control.closed_loop import r3rt_sensing, usrt_sensing
    from tail_control.control.r3rt import R3rtController
    from tail_control.control.usrt import UsrtController
    from tail_control.estimation.estimate import EstimateFlag, StateEstimate
    from tail_control.estimation.usrt_sensors import sensor_geometry

    from .transmission import load_transmission, reflected_inertia

    transmission = load_transmission(tail, **({"model": model} if tail == "r3rt" else {}))
    if tail == "usrt":
        def sensing():
            return usrt_sensing(model, sensor_geometry(sensors, model.beta_lim), sensors, None, method)

        def controller():
            return UsrtController(model, control, reflected_inertia(transmission))

        n, m = 12, 4
    else:
        def sensing():
            return r3rt_sensing(sensors, None)

        def controller():
            return R3rtController(model, control, reflected_inertia(transmission))

        n, m = 3, 3
    warm, ok = sensing(), np.ones(n, dtype=bool)
    warm.estimate(warm.measure(0.0, 0, np.zeros(n), np.zeros(n)))
    controller().step(StateEstimate(0.0, np.zeros(n), np.zeros(n), ok, ok, EstimateFlag.NONE),
                      Reference(np.zeros(m), np.zeros(m), np.zeros(m)))
    return LoopParts(model, transmission, sensing().estimate, controller(),
                     functools.partial(safe_command, tail, model),
                     escon.escon_speed_full_scale / escon.escon_voltage_full_scale)


def direct_loop(hw: TailHardware, reference: Callable[[float], Reference], control_period: float = 1e-3,
                record: bool = False, **kwargs) -> DirectLoop:
    """A DirectLoop with the library's default model, sensors, estimator, controller and transmission
    of ``hw``'s tail (``tail_dynamics``/``tail_control`` parameter files), control at ``control_period``
    [s]; kernels are compiled here (call it before ``hw.configure()``: the device's telemetry would
    fill the unread port meanwhile)."""
    import dataclasses

    from tail_control.config import load_control_parameters, load_sensor_parameters

    from tail_dynamics import r3rt, usrt

    tail = hw.config.tail
    r3rt_sensors, usrt_sensors = load_sensor_parameters()
    r3rt_control, usrt_control = load_control_parameters()
    model = usrt.load_usrt() if tail == "usrt" else r3rt.load_r3rt()
    control = dataclasses.replace(usrt_control if tail == "usrt" else r3rt_control,
                                  control_period=float(control_period))
    parts = loop_parts(tail, model, control, usrt_sensors if tail == "usrt" else r3rt_sensors, r3rt_sensors)
    return DirectLoop(hw, parts.transmission, parts.estimate, parts.controller, reference, parts.safe_command,
                      parts.speed_per_volt, control_period, record=record, **kwargs)
