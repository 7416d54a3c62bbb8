"""load_cell_driver: the six-axis load cell under the tail (sections 6.1.6, 8.1.4) as a lifecycle node.

configure: check the calibration and frame parameters, open the port, set the sample rate and
start streaming (``AT+SMPF``, ``AT+DCKMD=SUM``, ``AT+GSD``); activate: publish.  Every sample is calibrated, tared,
filtered with the 50-sample moving average and turned into the tail frame (Eq. 6.89,
:mod:`tail_drivers.load_cell`), then published on ``/tail/base_wrench`` (geometry_msgs/WrenchStamped:
the load the tail applies to its base, the convention of tail_control.converters), stamped with
the node clock's now() at arrival, or, with ``lockstep:=true`` (simulation on /clock), with the
sample's simulated time told by its package number, (p + 1) / rate (p unwrapped past 2^16; the
load_cell_emulator's lockstep grid), so the stamps do not depend on when the sample arrived.  ``~/tare``
(std_srvs/Trigger) takes the present filtered reading as zero.  ``/diagnostics``: samples, checksum
and framing errors, lost samples, link losses.  A lost port is reopened every ``reconnect_period``.
"""
from __future__ import annotations

import select
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from std_srvs.srv import Trigger
from tail_control.converters import base_wrench_to_msg, ns_to_stamp, seconds_to_stamp
from tail_control.node_support import (
    freeze_long_lived,
    LIFECYCLE_SETTINGS,
    NodeParameters,
    Setting,
    diagnostic_array,
    main_for,
    qos,
)
from tail_control.node_support.diagnostics import OK, WARN

from ..load_cell import (
    LOAD_CELL_SCHEMA,
    LoadCellDecoder,
    LoadCellProcessor,
    command,
    flat_schema,
    geometry_from_parameters,
    load_load_cell_parameters,
)

SCHEMA = {k: s for k, s in flat_schema(LOAD_CELL_SCHEMA).items() if k not in ("force_noise", "moment_noise")}
SETTINGS = {
    **LIFECYCLE_SETTINGS,
    "tail": Setting("usrt", "tail on the load cell (frame id of the wrench)", choices=("r3rt", "usrt")),
    "port": Setting("/dev/ttyUSB0", "serial device of the load cell (the emulator prints its pty path)"),
    "baudrate": Setting(921600, "serial baud rate", low=9600, high=12_000_000),
    "reconnect_period": Setting(0.5, "time between attempts to reopen a lost port [s]", low=0.01, high=60.0),
    "diagnostics_period": Setting(1.0, "time between /diagnostics messages [s]", low=0.05, high=60.0),
    "lockstep": Setting(False, "reliable lockstep QoS (simulation on /clock)"),
}


class LoadCellDriver(LifecycleNode):
    """ROS side of :class:`~tail_drivers.load_cell.LoadCellProcessor` (module doc)."""

    def __init__(self, **kwargs):
        super().__init__("load_cell_driver", **kwargs)
        self.params = NodeParameters(self)
        self.params.declare_settings(SETTINGS)
        defaults = {k: np.ravel(v) if np.ndim(v) else v for k, v in load_load_cell_parameters().items()}
        self.params.declare_specs(SCHEMA, defaults)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._serial = None
        self._thread = None
        self.stats = {"samples": 0, "link_losses": 0, "reconnects": 0, "last_error": ""}
        self._package = None     # lockstep: last package number and how often it wrapped
        self._wraps = 0

    def on_configure(self, state) -> TransitionCallbackReturn:
        values = self.params.values(SCHEMA)
        try:
            geometry = geometry_from_parameters(values)
        except ValueError as exc:
            self.get_logger().error(f"configure failed: {exc}")
            return TransitionCallbackReturn.FAILURE
        window = values["window"]
        if window != int(window):
            self.get_logger().error(f"configure failed: parameter 'window' must be whole, got {window}")
            return TransitionCallbackReturn.FAILURE
        self.processor = LoadCellProcessor(geometry, int(window))
        self.decoder = LoadCellDecoder()
        if not self._open():
            self.get_logger().error(f"configure failed: {self.stats['last_error']}")
            return TransitionCallbackReturn.FAILURE
        self.tail = self.params.get("tail")
        self.wrench_pub = self.create_lifecycle_publisher(
            WrenchStamped, "/tail/base_wrench", qos.command(1.0 / values["rate"], self.params.get("lockstep")))
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATUS)
        self.tare_srv = self.create_service(Trigger, "~/tare", self._srv_tare)
        self._stop.clear()
        self._thread = threading.Thread(target=self._io_loop, name="load_cell_io", daemon=True)
        self._thread.start()
        freeze_long_lived()      # built and warm: no full collector pass over it in the loops
        return TransitionCallbackReturn.SUCCESS

    def _open(self) -> bool:
        import serial
        try:
            self._serial = serial.Serial(self.params.get("port"), self.params.get("baudrate"), timeout=0,
                                         exclusive=True)
            self._serial.reset_input_buffer()
            rate = self.params.get("rate")
            self._serial.write(command(f"AT+SMPF={rate:g}") + command("AT+DCKMD=SUM") + command("AT+GSD"))
        except (serial.SerialException, OSError) as exc:
            self._serial = None
            self.stats["last_error"] = f"cannot open {self.params.get('port')}: {exc}"
            return False
        return True

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def _teardown(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
            self.destroy_publisher(self.wrench_pub)
            self.destroy_publisher(self.diag_pub)
            self.destroy_service(self.tare_srv)
        self._close()

    def _close(self) -> None:
        if self._serial is not None:
            try:
                self._serial.close()
            except OSError:
                pass
            self._serial = None

    def _io_loop(self) -> None:
        import serial
        next_diag, next_try = time.monotonic(), 0.0
        while not self._stop.is_set():
            port = self._serial
            if port is None:
                time.sleep(0.005)
                if time.monotonic() >= next_try:
                    next_try = time.monotonic() + self.params.get("reconnect_period")
                    if self._open():
                        self.stats["reconnects"] += 1
                        self.processor.filter.reset()
            else:
                try:
                    select.select([port.fileno()], [], [], 0.01)
                    data = port.read(port.in_waiting or 1)
                except (serial.SerialException, OSError, ValueError) as exc:
                    self.stats["link_losses"] += 1
                    self.stats["last_error"] = f"link lost: {exc}"
                    self._close()
                    continue
                for package, raw in self.decoder.feed(data):
                    with self._lock:
                        wrench = self.processor.update(raw)
                    self.stats["samples"] += 1
                    self.wrench_pub.publish(base_wrench_to_msg(wrench, self.tail, self._stamp(package)))
            if time.monotonic() >= next_diag:
                next_diag = time.monotonic() + self.params.get("diagnostics_period")
                self._diagnostics()

    def _stamp(self, package: int):
        """now(), or in lockstep the sample's simulated time (p + 1) / rate (module doc)."""
        if not self.params.get("lockstep"):
            return self.get_clock().now().to_msg()
        if self._package is not None:
            self._wraps += package < self._package
        self._package = package
        return ns_to_stamp(round((self._wraps * 65536 + package + 1) * 1e9 / self.params.get("rate")))

    def _diagnostics(self) -> None:
        c = self.decoder.counters
        values = {**self.stats, "checksum_errors": c.checksum_errors, "framing_errors": c.framing_errors,
                  "lost_samples": c.lost_samples, "port": self.params.get("port"),
                  "tare_offset": np.round(self.processor.offset, 4).tolist()}
        up = self._serial is not None
        self.diag_pub.publish(diagnostic_array(seconds_to_stamp(self.get_clock().now().nanoseconds * 1e-9),
                                               self.get_name(), OK if up else WARN,
                                               "streaming" if up else f"reconnecting: {self.stats['last_error']}",
                                               values, hardware_id=self.params.get("port")))

    def _srv_tare(self, request, response):
        with self._lock:
            if not self.processor.filter.full:
                response.success = False
                response.message = f"need {self.processor.filter.window} samples in the filter first"
                return response
            offset = self.processor.tare()
        response.success, response.message = True, f"tared; offset (load-cell frame) {np.round(offset, 4).tolist()}"
        return response


main = main_for(LoadCellDriver)
