"""The hardware interface against the emulated MCU (firmware core + plant) through a real pty.

The emulator steps in lockstep on its own thread (one period per set point answering its latest
telemetry): this process also runs the test, and a loaded machine must not starve the answers
into a watchdog trip the test does not mean.  The assertions are on the firmware's and the
interface's states and counters, and on times read from the emulator's clock, never on
wall-clock durations.
"""
import dataclasses
import threading
import time

import numpy as np
import pytest
from tail_drivers.emulator.device import EmulatedMcu
from tail_drivers.hardware.config import load_driver_config
from tail_drivers.hardware.interface import HardwareError, HardwareState, TailHardware
from tail_drivers.hardware.links import SerialLink
from tail_drivers.hardware.readings import MotorStates
from tail_control.config import load_sensor_parameters

from node_graph import power_on, until

from tail_drivers import protocol as p
from tail_drivers import transmission as tm


@pytest.fixture
def rig(tmp_path):
    mcu = EmulatedMcu("usrt", link=tmp_path / "ttyTAIL", lockstep=True)
    stop = threading.Event()
    thread = threading.Thread(target=mcu.run_lockstep, args=(stop,), daemon=True)
    thread.start()
    config = dataclasses.replace(load_driver_config("usrt"), watchdog_timeout=0.2)
    hw = TailHardware(config, SerialLink(mcu.path))
    hw.mcu = mcu
    yield mcu, hw
    stop.set()
    thread.join(5.0)
    hw.close()
    mcu.close()


def _patient(hw):
    """Link and reply timeouts far above a loaded machine's interpreter stalls (for tests that do
    not test link loss, or not yet: 100 ms of silence was once a starved thread, not a lost link);
    returns the configuration it replaced."""
    configured, hw.config = hw.config, dataclasses.replace(hw.config, link_timeout=120.0, reply_timeout=30.0)
    return configured


def _drive(hw, values, seconds):
    """Answer every telemetry frame with ``values`` for ``seconds`` of emulator time; returns frames seen."""
    end, n = hw.mcu.time + seconds, 0
    give_up = time.monotonic() + 20 * seconds + 5.0
    while hw.mcu.time < end and time.monotonic() < give_up:
        if hw.read() is not None:
            hw.write(values)
            n += 1
        time.sleep(2e-4)
    return n


def test_configure_enable_and_current_set_points_reach_the_tensions(rig):
    mcu, hw = rig
    _patient(hw)
    hw.configure()
    assert hw.state is HardwareState.INACTIVE
    assert hw.hello.tail_kind == p.TailKind.USRT and hw.hello.n_motors == 6
    assert not hw.write(np.zeros(6))                        # nothing goes out while INACTIVE
    assert hw.stats.refused_inactive == 1
    hw.enable()
    assert hw.state is HardwareState.ACTIVE and mcu.firmware.power
    want = np.full(6, 10.0)
    currents = tm.motor_currents(mcu.plant.tr, want)
    assert _drive(hw, currents, 1.0) > 100
    applied = [m.applied_A_or_rad_s for m in hw.telemetry.motors]
    assert applied == pytest.approx(currents, rel=1e-6)     # float32 on the wire
    assert len(hw.stats.roundtrip) > 50
    # the emulated cables carry the tensions the transmission was asked for (within the
    # settling left after 1 s, see test_emulator_plant)
    assert mcu.plant.inputs == pytest.approx(want, rel=0.05)


def test_nonfinite_refused_and_out_of_range_clamped(rig):
    mcu, hw = rig
    _patient(hw)
    hw.configure()
    hw.enable()
    _drive(hw, np.zeros(6), 0.05)
    sent = hw.stats.setpoints_sent
    for bad in (np.nan, np.inf, -np.inf):
        assert not hw.write([0.1, 0.1, bad, 0.1, 0.1, 0.1])
    assert hw.stats.refused_nonfinite == 3 and hw.stats.setpoints_sent == sent
    clamped = hw.stats.clamped_values
    n = _drive(hw, [40.0, -40.0, 0.0, 0.0, 0.0, 1.0], 0.1)
    assert hw.stats.clamped_values == clamped + 2 * n
    assert hw.state is HardwareState.ACTIVE
    assert [m.applied_A_or_rad_s for m in hw.telemetry.motors[:2]] == [15.0, -15.0]
    # the firmware refuses a NaN set point itself when one gets past the interface
    rejected = mcu.firmware.rejected_commands
    hw.link.send(p.Setpoint(hw.telemetry_seq, (float("nan"),) * 6))
    _drive(hw, [40.0, -40.0, 0.0, 0.0, 0.0, 1.0], 0.05)
    assert mcu.firmware.rejected_commands == rejected + 1
    assert mcu.firmware.applied()[:2] == [15.0, -15.0] and mcu.firmware.power


def test_link_loss_trips_the_watchdog_on_the_emulator_clock_and_the_driver_recovers(rig):
    mcu, hw = rig
    configured = _patient(hw)             # no loss but the one below (a starved 0.1 s once counted as one)
    hw.configure()
    hw.enable()
    _drive(hw, np.full(6, 0.2), 0.2)
    assert hw.stats.link_losses == 0
    generation = hw.generation
    hw.config = configured                # the configured link timeout from here on
    mcu.lockstep_timeout = 0.002          # nobody will answer now: step on after 2 ms of wall time
    mcu.disconnect()
    # the emulator's thread notes the power-off time just after the core switched off: wait for both
    assert until(lambda: not mcu.firmware.power and mcu.power_off_time is not None, 30.0)
    assert mcu.lockstep_timeouts > 0
    timeout = hw.config.watchdog_timeout
    # power off within the watchdog timeout (+ one 1 ms core update) of the last applied set point
    elapsed = mcu.power_off_time - mcu.last_setpoint_time
    assert timeout - 1e-9 <= elapsed <= timeout + 1e-3 + 1e-9
    assert mcu.firmware.faults & p.Fault.WATCHDOG
    assert until(lambda: hw.read() is None and hw.state is HardwareState.UNCONFIGURED)
    assert hw.stats.link_losses == 1 and "link lost" in hw.stats.last_error
    assert not hw.write(np.zeros(6), generation)              # from before the loss: never sent
    mcu.reconnect()
    assert hw.reconnect()
    assert hw.state is HardwareState.FAULT and hw.device_faults & p.Fault.WATCHDOG
    assert not hw.write(np.zeros(6), generation) and hw.stats.refused_stale == 2
    with pytest.raises(HardwareError, match="FAULT_LATCHED"):
        hw.enable()
    hw.clear()
    hw.enable()
    assert hw.state is HardwareState.ACTIVE
    assert _drive(hw, np.zeros(6), 0.1) > 5


def test_estop_stays_latched_through_a_reconnect(rig):
    mcu, hw = rig
    configured = _patient(hw)             # no loss but the one below
    hw.configure()
    hw.enable()
    _drive(hw, np.zeros(6), 0.05)
    hw.estop()
    assert hw.state is HardwareState.FAULT and not mcu.firmware.power
    assert mcu.firmware.faults & p.Fault.ESTOP
    hw.config = configured
    mcu.disconnect()
    assert until(lambda: hw.read() is None and hw.state is HardwareState.UNCONFIGURED)
    mcu.reconnect()
    assert hw.reconnect()
    assert hw.state is HardwareState.FAULT and hw.device_faults & p.Fault.ESTOP
    with pytest.raises(HardwareError):
        hw.enable()
    assert not mcu.firmware.power
    hw.clear()
    assert hw.state is HardwareState.INACTIVE and mcu.firmware.faults == p.Fault.NONE


def test_wrong_device_is_refused(rig):
    mcu, _ = rig
    hw = TailHardware(load_driver_config("r3rt"), SerialLink(mcu.path))
    hw.mcu = mcu
    with pytest.raises(HardwareError, match="tail USRT, expected R3RT"):
        hw.configure()
    assert hw.state is HardwareState.UNCONFIGURED and not hw.link_up


def test_can_backend_on_a_virtual_bus():
    """The same interface over python-can's virtual bus, the emulated MCU behind a CAN port."""
    from tail_drivers.emulator.can_port import CanPort
    from tail_drivers.hardware.links import CanLink
    channel = f"tail_test_{time.monotonic_ns()}"
    # lockstep and reply timeouts far above the interpreter stalls of a loaded machine (seconds): a
    # lockstep timeout then means a step nobody answered, not a starved thread
    mcu = EmulatedMcu("usrt", port=CanPort("virtual", channel, node=3), lockstep=True, lockstep_timeout=60.0)
    stop = threading.Event()
    thread = threading.Thread(target=mcu.run_lockstep, args=(stop,), daemon=True)
    thread.start()
    config = dataclasses.replace(load_driver_config("usrt"), watchdog_timeout=0.2)
    hw = TailHardware(config, CanLink("virtual", channel, node=3))
    hw.mcu = mcu
    # and the link timeout too: a driver thread starved past it closes the link, never answers the
    # frame the lockstep emulator waits for, and the run stalls (seen under load: 13-23 frames, then
    # nothing for the 11 s _drive allows)
    _patient(hw)
    try:
        hw.configure()
        hw.enable()
        currents = tm.motor_currents(mcu.plant.tr, np.full(6, 6.0))
        assert _drive(hw, currents, 0.3) > 100
        assert [m.applied_A_or_rad_s for m in hw.telemetry.motors] == pytest.approx(currents, rel=1e-6)
        assert len(hw.telemetry.distances_m) == 12 and len(hw.telemetry.gyros_rad_s) == 21
        assert hw.link.counters.dropped == 0 and mcu.lockstep_timeouts == 0
        assert len(hw.stats.roundtrip) > 50          # applied_seq names our own set points over CAN
        hw.estop()
        assert mcu.firmware.faults & p.Fault.ESTOP and not mcu.firmware.power
    finally:
        stop.set()
        thread.join(5.0)
        hw.close()
        mcu.close()


@pytest.mark.parametrize("tail, delay_steps", [("r3rt", 1), ("usrt", 0)])
def test_set_point_reaches_the_escon_after_the_slip_ring_delay(tail, delay_steps):
    """Stepped by hand: the R3RT's set points wait for the master's next tick and cross the slip ring
    (270 us at 1 Mbaud, within the next period), the USRT's reach its ESCONs in the period they arrive."""
    import serial
    mcu = EmulatedMcu(tail)
    assert (mcu.slip_ring is not None) == (tail == "r3rt")
    port = serial.Serial(mcu.path, 115200, timeout=0)
    encoder, config = p.FrameEncoder(), load_driver_config(tail)
    try:
        power_on(port, config, mcu.step, encoder=encoder)
        assert mcu.firmware.power
        for _ in range(3):
            mcu.step()
        n = config.n_motors
        port.write(encoder.encode(p.Setpoint(0, (1.0,) + (0.0,) * (n - 1))))
        port.flush()
        time.sleep(0.01)
        currents = []
        for _ in range(3):
            mcu.step()
            currents.append(mcu.plant.current[0])
        assert mcu.firmware.applied()[0] == 1.0
        # first-order current loop at 1 kHz: 1 - exp(-2 pi) = 99.8 % of the set point after 1 ms
        assert currents[delay_steps] == pytest.approx(1.0 - np.exp(-2 * np.pi), rel=1e-3)
        assert all(c == 0.0 for c in currents[:delay_steps])
    finally:
        port.close()
        mcu.close()


class _ScriptedLink:
    """A link whose received frames the test supplies; numbers what is sent from 0."""

    is_open = True

    def __init__(self):
        self.counters = p.DecoderCounters()
        self.inbox, self.next_seq = [], 0

    def send(self, message):
        self.next_seq += 1
        return self.next_seq - 1

    def receive(self):
        frames, self.inbox = self.inbox, []
        return frames


def _telemetry(applied_seq, status=p.Status.POWER_ON | p.Status.CONFIGURED):
    return p.Telemetry(1000, applied_seq, p.State.ACTIVE, status, p.Fault.NONE, 0, 0,
                       (p.MotorTelemetry(0, 0.0, 0.0, 0.0),) * 6, (0.0,) * 12, (0.0,) * 21)


def test_superseded_set_points_and_reply_telemetry_are_told_apart():
    """Two set points within one telemetry period: the device applies both and names the second;
    the first is superseded, not lost.  A REPLY telemetry confirms a set point (round trip) but is
    no new sample: read() does not hand it out to be answered (no ping-pong with the device)."""
    hw = TailHardware(load_driver_config("usrt"), _ScriptedLink())
    hw.state = HardwareState.ACTIVE
    assert hw.write(np.zeros(6)) and hw.write(np.zeros(6))       # seqs 0 and 1
    hw.link.inbox = [p.Frame(10, _telemetry(1))]
    assert hw.read() is not None and hw.telemetry_seq == 10
    st = hw.stats
    assert (st.setpoints_sent, st.setpoints_reported, st.setpoints_superseded, len(st.roundtrip)) == (2, 1, 1, 1)
    assert hw.write(np.zeros(6))                                   # seq 2, answered by a reply
    hw.link.inbox = [p.Frame(11, _telemetry(2, p.Status.POWER_ON | p.Status.CONFIGURED | p.Status.REPLY))]
    assert hw.read() is None and hw.telemetry_seq == 10
    assert (st.setpoints_reported, st.setpoints_superseded, st.reply_frames, st.telemetry_frames) == (2, 1, 1, 1)


def test_reply_telemetry_confirms_every_set_point_in_lockstep(tmp_path):
    """With REPLY_TELEMETRY each set point is reported applied before the next periodic frame (none
    superseded, none unconfirmed but the one in flight), and the lockstep emulator keeps stepping on
    the answers to its periodic frames (a reply is not a frame it waits on: no lockstep timeout)."""
    mcu = EmulatedMcu("usrt", link=tmp_path / "ttyTAIL", lockstep=True, lockstep_timeout=60.0)
    stop = threading.Event()
    thread = threading.Thread(target=mcu.run_lockstep, args=(stop,), daemon=True)
    thread.start()
    config = dataclasses.replace(load_driver_config("usrt"), watchdog_timeout=0.2, link_timeout=120.0,
                                 reply_timeout=30.0, reply_telemetry=True)   # no false timeouts on GIL stalls
    hw = TailHardware(config, SerialLink(mcu.path))
    hw.mcu = mcu
    try:
        hw.configure()
        hw.enable()
        n = _drive(hw, np.full(6, 0.2), 0.1)
        st = hw.stats
        # 100 periods stepped, each on an answer; the frame the last step sends may come after the
        # window closed (the loop reads the emulator's clock from another thread): 99 or 100 read
        assert n >= 99 and mcu.lockstep_timeouts == 0
        assert st.setpoints_superseded == 0 and st.setpoints_sent - st.setpoints_reported <= 1
        assert st.reply_frames >= st.setpoints_reported - 1 and len(st.roundtrip) == st.setpoints_reported
        assert hw.link.counters.dropped == 0 and hw.link.counters.frames_missed == 0
    finally:
        stop.set()
        thread.join(5.0)
        hw.close()
        mcu.close()


def test_usrt_current_monitors_report_the_modelled_motor_currents(tmp_path):
    """The ESCON AO2 current monitors (on the sketch's second multiplexer, firmware/README.md):
    each telemetry frame's currents, converted as the driver node converts them, equal the emulated
    ESCON currents of that sample within the monitor's noise and the 12-bit ADC step."""
    mcu = EmulatedMcu("usrt", link=tmp_path / "ttyTAIL", lockstep=True)
    truth = {}

    def record(m):                        # the currents (and motor speeds) the sample of this instant was read from
        truth[m.steps * m._period_us] = (m.plant.current.copy(), m.plant.motor_speed.copy())
    stop = threading.Event()
    thread = threading.Thread(target=mcu.run_lockstep, args=(stop,), kwargs={"on_step": record}, daemon=True)
    thread.start()
    hw = TailHardware(load_driver_config("usrt"), SerialLink(mcu.path))
    hw.mcu = mcu
    _patient(hw)
    config = hw.config
    try:
        hw.configure()
        hw.enable()
        states = MotorStates("usrt", hw.hello.encoder_counts_per_rev, load_sensor_parameters()[0],
                             config.current_monitor_full_scale)
        setpoint = np.array([1.0, 2.5, -0.5, 0.3, 0.0, 4.0])
        pairs, give_up = [], time.monotonic() + 120.0
        while len(pairs) < 150 and time.monotonic() < give_up:
            telemetry = hw.read()
            if telemetry is None:
                time.sleep(2e-4)
                continue
            hw.write(setpoint)
            if telemetry.device_time_us in truth:
                pairs.append((states(telemetry)[2], *truth[telemetry.device_time_us]))
    finally:
        stop.set()
        thread.join(5.0)
        hw.close()
        mcu.close()
    assert len(pairs) == 150
    measured, model, w = (np.array(x) for x in zip(*pairs, strict=True))
    e = mcu.plant.params.escon
    per_volt = config.current_monitor_full_scale / load_sensor_parameters()[0].escon_voltage_full_scale
    noise = e["current_voltage_noise"] * per_volt                           # [A] std
    lsb = 2 * load_sensor_parameters()[0].escon_voltage_full_scale / 2 ** mcu.plant.params.adc["bits"] * per_volt
    residual = measured - model
    assert np.all(np.isfinite(measured))
    assert np.abs(residual).max() <= 5 * noise + lsb
    assert 0.5 < residual.std() / np.hypot(noise, lsb / np.sqrt(12)) < 1.5
    # and the model is the ESCON following its set points (first-order lag, 1 kHz) inside the band its
    # output voltage leaves against the back-EMF: a motor whose cable went slack (-0.5 A pays out) runs up
    # to near its no-load speed, where the current it can still drive is i_stall (1 - k_t w / V)
    p = mcu.plant.escon.params
    emf = p.torque_constant * w[-100:] / p.output_voltage
    expected = np.clip(setpoint, -p.stall_current * (1 + emf), p.stall_current * (1 - emf))
    assert model[-100:].mean(axis=0) == pytest.approx(expected.mean(axis=0), abs=0.01)
