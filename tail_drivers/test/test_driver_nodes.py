"""teensy_driver and mcu_emulator as ROS nodes: data flow, /diagnostics on a lost and returning
device, e-stop through the service latched across a reconnect, refusals reported.

Both nodes and a probe run composed on one multi-threaded executor (the emulator and the driver
each keep their own I/O thread, as when they run as separate executables).  The watchdog is
1 s of emulator time and the driver's link timeout 1 s: this one process runs both ends, whose
threads (and the executor's) share one interpreter lock, and a thread may wait hundreds of ms for
it; a loaded machine must not starve the driver into a trip or loss the test does not mean.  The
losses it means are a closed pty, which the driver's next read reports at once.
"""

import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from tail_control.converters import seconds_to_stamp
from tail_control.estimation.usrt_sensors import sensor_distances
from node_graph import composed, private_domain, until
from tail_control.node_support import bring_up, qos
from tail_drivers.nodes.mcu_emulator import McuEmulator
from tail_drivers.nodes.teensy_driver import TeensyDriver

from tail_drivers import protocol as p
from tail_drivers import transmission as tm
from tail_msgs.msg import ActuatorCommand, UsrtSensorFrame


class Probe(Node):
    def __init__(self):
        super().__init__("driver_probe")
        self.raw, self.motor, self.diag = [], [], []
        self.create_subscription(UsrtSensorFrame, "/tail/sensors/raw", self.raw.append, qos.sensor(0.002))
        self.create_subscription(JointState, "/tail/motor_states", self.motor.append, qos.sensor(0.002))
        self.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, qos.STATUS)
        self.command_pub = self.create_publisher(ActuatorCommand, "/tail/actuator_command", qos.command(0.002))
        self.services_ = {n: self.create_client(Trigger, f"/teensy_driver/{n}") for n in ("enable", "estop", "clear")}

    def driver_status(self):
        for msg in reversed(self.diag):
            for s in msg.status:
                if s.name == "teensy_driver":
                    return s.level[0], s.message, {kv.key: kv.value for kv in s.values}
        return None


@pytest.fixture
def graph(tmp_path):
    rclpy.init(domain_id=private_domain())
    link = str(tmp_path / "ttyTAIL")
    emulator = McuEmulator(parameter_overrides=[Parameter("tail", value="usrt"), Parameter("device_link", value=link)])
    driver = TeensyDriver(parameter_overrides=[
        Parameter("tail", value="usrt"), Parameter("port", value=link), Parameter("diagnostics_period", value=0.1),
        Parameter("reconnect_period", value=0.05), Parameter("watchdog_timeout", value=1.0),
        Parameter("command_timeout", value=0.5), Parameter("reply_timeout", value=1.0),
        Parameter("link_timeout", value=1.0)])
    probe = Probe()
    with composed(emulator, driver, probe):
        yield emulator, driver, probe


def _call(probe, name):
    client = probe.services_[name]
    assert client.wait_for_service(5.0)
    future = client.call_async(Trigger.Request())
    assert until(future.done)
    return future.result()


def _command(probe, values, mode=ActuatorCommand.MODE_CABLE_TENSION):
    msg = ActuatorCommand(tail="usrt", mode=mode, values=[float(v) for v in values])
    msg.header.stamp = seconds_to_stamp(probe.get_clock().now().nanoseconds * 1e-9)
    probe.command_pub.publish(msg)


def test_frames_commands_loss_recovery_and_estop(graph):
    emulator, driver, probe = graph
    mcu = emulator.mcu
    driver.trigger_configure()              # INACTIVE: link up, frames flow, power off
    assert until(lambda: len(probe.raw) > 20 and len(probe.motor) > 20)
    assert not mcu.firmware.power
    # with zero current the tail settles under gravity and its springs; at rest the published
    # distances are the sensor model's at the emulated state, within noise (0.02 mm std) and LSB
    assert until(lambda: mcu.time > 3.0, 120.0)   # emulator time: a loaded machine runs it slower
    assert np.max(np.abs(mcu.plant.qd)) < 1e-3
    true = sensor_distances(mcu.plant.geometry, mcu.plant.q)
    n = len(probe.raw)
    assert until(lambda: len(probe.raw) > n + 5)
    frame = probe.raw[-1]
    assert frame.header.frame_id.startswith("usrt")
    assert np.allclose(frame.distances, true, atol=1.5e-4)

    bring_up(driver)                         # ACTIVE: power on; from here commands feed the watchdog
    assert mcu.firmware.power

    # cable tensions -> transmission currents -> firmware set points
    want = tm.motor_currents(mcu.plant.tr, np.full(6, 8.0))
    assert until(lambda: (_command(probe, [8.0] * 6) or True)
                  and np.allclose(mcu.firmware.applied(), want, rtol=0.05, atol=0.01))
    # a velocity command while the motors are in current mode is refused and reported
    _command(probe, [1.0] * 6, ActuatorCommand.MODE_MOTOR_VELOCITY)
    assert until(lambda: (probe.driver_status() or (0, "", {}))[2].get("refused_mode") == "1")
    # NaN tensions never reach the firmware; counted
    _command(probe, [np.nan] * 6)
    assert until(lambda: int((probe.driver_status() or (0, "", {}))[2].get("refused_nonfinite", "0")) >= 1)

    # the device disappears: the firmware watchdog powers off, the driver reports the loss
    mcu.disconnect()
    # the emulator's thread notes the power-off time just after the core switched off: wait for both
    assert until(lambda: not mcu.firmware.power and mcu.power_off_time is not None, 30.0)
    assert mcu.firmware.faults & p.Fault.WATCHDOG
    assert 1.0 - 1e-9 <= mcu.power_off_time - mcu.last_setpoint_time <= 1.0 + 1e-3 + 1e-9
    assert until(lambda: (probe.driver_status() or (0, "", {}))[0] == 1 and "link lost" in probe.driver_status()[1])
    # it comes back: the driver reconnects, reports the latched watchdog, power stays off
    mcu.reconnect()
    assert until(lambda: (probe.driver_status() or (0, "", {}))[2].get("reconnects") == "1", 30.0)
    assert until(lambda: probe.driver_status()[0] == 2 and "WATCHDOG" in probe.driver_status()[1])
    assert not mcu.firmware.power
    assert _call(probe, "clear").success
    assert _call(probe, "enable").success and mcu.firmware.power

    # e-stop from the service reaches the firmware and stays latched through a reconnect
    assert _call(probe, "estop").success
    assert mcu.firmware.faults & p.Fault.ESTOP and not mcu.firmware.power
    mcu.disconnect()
    assert until(lambda: "link lost" in (probe.driver_status() or (0, "", {}))[1])
    mcu.reconnect()
    assert until(lambda: (probe.driver_status() or (0, "", {}))[2].get("reconnects") == "2", 30.0)
    assert until(lambda: "ESTOP" in probe.driver_status()[1])
    enable = _call(probe, "enable")
    assert not enable.success and "FAULT_LATCHED" in enable.message and not mcu.firmware.power
    assert _call(probe, "clear").success and mcu.firmware.faults == p.Fault.NONE


def test_lockstep_publishes_clock_and_steps_per_answered_frame(tmp_path):
    """mcu_emulator mode:=lockstep: /clock advances one 1 ms period per set point answering the
    latest telemetry.  A probe answers every second raw frame only, 30 ms of wall time late (a
    500 Hz inner loop on a loaded machine): the driver answers the frame between with that command
    (its sample lies within the 2 ms control period), never a frame the probe owes (the emulator
    waits for it, however late), and the link does not count as lost.  Every raw frame carries its
    sample's device time: the /clock time the emulator published for it."""
    rclpy.init(domain_id=private_domain())
    link = str(tmp_path / "ttyTAIL")
    emulator = McuEmulator(parameter_overrides=[
        Parameter("tail", value="usrt"), Parameter("device_link", value=link), Parameter("mode", value="lockstep"),
        Parameter("lockstep_timeout", value=5.0)])
    driver = TeensyDriver(parameter_overrides=[
        Parameter("tail", value="usrt"), Parameter("port", value=link), Parameter("lockstep", value=True),
        Parameter("use_sim_time", value=True), Parameter("control_period", value=0.002),
        Parameter("link_timeout", value=10.0),    # longer than the emulator's lockstep wait (5 s)
        Parameter("reply_timeout", value=2.0)])   # HELLO / ENABLE answers: above in-process GIL stalls
    probe = Node("lockstep_probe")
    clocks, stamps, waited = [], [], []
    from rosgraph_msgs.msg import Clock
    probe.create_subscription(Clock, "/clock", lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec),
                              qos.CLOCK)
    command_pub = probe.create_publisher(ActuatorCommand, "/tail/actuator_command", qos.command(0.001, True))

    def answer(frame):
        stamp = frame.header.stamp.sec * 10**9 + frame.header.stamp.nanosec
        stamps.append(stamp)
        # every second frame from the first powered one: before power on the emulator paces itself on the
        # wall clock, so that frame's stamp is an even or an odd millisecond, and the driver has no command
        # to answer it with
        if (stamp - stamps[0]) % 2_000_000:
            return
        time.sleep(0.03)
        waited.append((stamp, round(emulator.mcu.time * 1e9)))   # the emulator still at this sample
        msg = ActuatorCommand(tail="usrt", mode=ActuatorCommand.MODE_MOTOR_CURRENT, values=[0.1] * 6)
        msg.header.stamp = frame.header.stamp
        command_pub.publish(msg)
    # its own callback group: the late answers must not hold up the /clock reader
    probe.create_subscription(UsrtSensorFrame, "/tail/sensors/raw", answer, qos.sensor(0.001, True),
                              callback_group=MutuallyExclusiveCallbackGroup())
    with composed(emulator, driver, probe):
        # configured, then both streams matched before power on: the first powered sample goes out at
        # activation, and a reader matched after it never sees it (the emulator then waits out its timeout)
        assert driver.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert until(lambda: driver.raw_pub.get_subscription_count() >= 1
                     and command_pub.get_subscription_count() >= 1, 60.0)
        bring_up(driver)
        mcu = emulator.mcu
        start = mcu.steps
        assert until(lambda: mcu.steps > start + 200, 60.0)
        assert mcu.firmware.power and mcu.lockstep_timeouts == 0
        assert driver.hw.stats.link_losses == 0 and driver.hw.stats.reconnects == 0
        assert mcu.firmware.applied() == pytest.approx([0.1] * 6)
        ticks = np.diff(np.array(clocks[-200:]))
        # one period per step, exactly, in ns (a keep-last-1 reader may skip a tick, never split one)
        assert np.all(ticks > 0) and np.all(ticks % 1_000_000 == 0) and np.median(ticks) == 1_000_000
        assert clocks[-1] <= round(mcu.time * 1e9)
        # raw stamps: strictly increasing whole milliseconds, each one a /clock tick the emulator published
        active = np.array(stamps[-150:])
        assert np.all(np.diff(active) > 0) and np.all(active % 1_000_000 == 0)
        assert until(lambda: clocks[-1] >= active[-1])
        owed = np.array(waited[-50:])
        assert len(owed) == 50 and np.array_equal(owed[:, 0], owed[:, 1])
        assert set(active.tolist()) <= set(clocks)


def test_device_time_unwraps_the_32_bit_microsecond_clock():
    from tail_drivers.hardware.readings import DeviceTime
    clock = DeviceTime()
    assert [clock(us) for us in (0, 1000, 2**32 - 500)] == [0, 1_000_000, (2**32 - 500) * 1000]
    assert clock(500) == (2**32 + 500) * 1000       # wrapped once: 1 ms after the previous sample
    assert clock(2000) == (2**32 + 2000) * 1000
