"""Links to the MCU: protocol frames over a serial port (pyserial) or a CAN bus (python-can).

Both have ``open``, ``close``, ``send(message) -> seq``, ``receive() -> [Frame]``, ``wait(timeout)``
(block until something may be received) and ``counters`` (the decoder's).

A link numbers and sends messages and returns the valid frames received; it raises
:class:`LinkError` when the device is gone (unplugged, rebooted, pty closed), so the
hardware interface can count the loss and reconnect.  Every dropped frame is counted
by the protocol's decoder (``counters``).
"""
from __future__ import annotations

import contextlib

from .. import protocol as p


class LinkError(OSError):
    """The device cannot be reached (open failed, read or write failed)."""


class SerialLink:
    """COBS frames over a serial port: a USB CDC device such as /dev/ttyACM0, or the emulator's pty."""

    def __init__(self, port: str, baudrate: int = 2_000_000, write_timeout: float = 0.1):
        self.port, self.baudrate, self.write_timeout = port, int(baudrate), float(write_timeout)
        self._serial = None
        self._encoder = p.FrameEncoder()
        self._decoder = p.StreamDecoder()

    @property
    def is_open(self) -> bool:
        return self._serial is not None

    @property
    def counters(self) -> p.DecoderCounters:
        return self._decoder.counters

    def open(self) -> None:
        """Open the port and discard whatever it buffered (frames from before this session)."""
        import serial
        self.close()
        try:
            # send() writes the descriptor itself (_write_all), so no pyserial write timeout
            self._serial = serial.Serial(self.port, self.baudrate, timeout=0, exclusive=True)
            self._serial.reset_input_buffer()
            self._serial.reset_output_buffer()
        except (serial.SerialException, OSError, ValueError) as exc:
            self._serial = None
            raise LinkError(f"cannot open {self.port}: {exc}") from exc
        self.start_session()

    def start_session(self) -> None:
        """Number frames from 0 again and forget the peer's sequence (a new HELLO exchange follows)."""
        self._encoder.reset()
        self._decoder.reset_sequence()

    def close(self) -> None:
        if self._serial is not None:
            try:
                self._serial.close()
            except OSError:
                pass
            self._serial = None

    def send(self, message) -> int:
        """Send one message; returns its sequence number."""
        import serial
        if self._serial is None:
            raise LinkError(f"{self.port} is not open")
        seq = self._encoder.next_seq
        try:
            self._write_all(self._encoder.encode(message))
        except (serial.SerialException, OSError) as exc:
            self.close()
            raise LinkError(f"write to {self.port} failed: {exc}") from exc
        return seq

    def _write_all(self, data: bytes) -> None:
        """Write every byte, waiting at most ``write_timeout`` [s] for the port to take the rest.

        Only a port that stops taking bytes is a loss: a frame written whole counts as sent however
        long this thread waited for the interpreter meanwhile (pyserial's own write timeout would
        report that wait as a failure after the bytes had gone out).
        """
        import os
        import select
        import time
        fd, view, deadline = self._serial.fileno(), memoryview(data), None
        while view:
            try:
                view = view[os.write(fd, view):]    # the port is non-blocking (opened by pyserial)
            except BlockingIOError:
                pass
            if not view:
                return
            if deadline is None:
                deadline = time.monotonic() + self.write_timeout
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([], [fd], [], left)[1]:
                raise OSError(f"port took {len(data) - len(view)} of {len(data)} bytes within "
                              f"{self.write_timeout * 1e3:.0f} ms")

    def receive(self) -> list[p.Frame]:
        """Every complete valid frame received so far (never blocks)."""
        import serial
        if self._serial is None:
            raise LinkError(f"{self.port} is not open")
        try:
            data = self._serial.read(self._serial.in_waiting or 1)
        except (serial.SerialException, OSError) as exc:
            self.close()
            raise LinkError(f"read from {self.port} failed: {exc}") from exc
        return self._decoder.feed(data) if data else []

    def fileno(self) -> int | None:
        """File descriptor to wait on (select), or None when closed."""
        return self._serial.fileno() if self._serial is not None else None

    def wait(self, timeout: float) -> bool:
        """Block until bytes may be read or ``timeout`` [s] passed (never raises); True when bytes
        wait (``wait(0)``: is anything there now?)."""
        import select
        import time
        fd = self.fileno()
        if fd is None:
            time.sleep(timeout)
            return False
        try:
            return bool(select.select([fd], [], [], timeout)[0])
        except (OSError, ValueError):      # closed meanwhile
            return False


class CanLink:
    """Protocol frames over classic CAN (tail_drivers.protocol.can: id = type << 4 | node, 7-byte segments).

    ``interface`` and ``channel`` are python-can's (``socketcan``/``can0`` on Linux with a USB-CAN
    adapter, ``virtual`` for tests); ``node`` is the device's bus address (0..15).
    """

    def __init__(self, interface: str = "socketcan", channel: str = "can0", node: int = 1,
                 bitrate: int | None = None):
        from ..protocol.can import CanDecoder, CanEncoder
        self.interface, self.channel, self.node, self.bitrate = interface, channel, int(node), bitrate
        self.port = f"{interface}:{channel} node {node}"
        self._bus = None
        self._encoder = CanEncoder(self.node)
        self._decoder = CanDecoder(self.node)
        self._held = []

    @property
    def is_open(self) -> bool:
        return self._bus is not None

    @property
    def counters(self) -> p.DecoderCounters:
        return self._decoder.counters

    def open(self) -> None:
        import can
        self.close()
        kwargs = {"interface": self.interface, "channel": self.channel}
        if self.bitrate:
            kwargs["bitrate"] = self.bitrate
        try:
            self._bus = can.Bus(**kwargs)
        except (can.CanError, OSError, ValueError) as exc:
            self._bus = None
            raise LinkError(f"cannot open CAN {self.port}: {exc}") from exc
        while self._bus.recv(timeout=0) is not None:     # frames from before this session
            pass
        self.start_session()

    def start_session(self) -> None:
        self._encoder.next_seq = 0
        self._decoder.reset_sequence()

    def close(self) -> None:
        if self._bus is not None:
            bus, self._bus = self._bus, None
            with contextlib.suppress(Exception):     # a failing adapter must not stop the close
                bus.shutdown()
        self._held = []

    def send(self, message) -> int:
        import can
        if self._bus is None:
            raise LinkError(f"CAN {self.port} is not open")
        seq = self._encoder.next_seq
        try:
            for m in self._encoder.encode(message):
                self._bus.send(m)
        except (can.CanError, OSError) as exc:
            self.close()
            raise LinkError(f"CAN send on {self.port} failed: {exc}") from exc
        return seq

    def receive(self) -> list[p.Frame]:
        import can
        if self._bus is None:
            raise LinkError(f"CAN {self.port} is not open")
        frames = []
        try:
            pending, self._held = self._held, []
            while True:
                m = pending.pop(0) if pending else self._bus.recv(timeout=0)
                if m is None:
                    return frames
                frame = self._decoder.feed(m)
                if frame is not None:
                    frames.append(frame)
        except (can.CanError, OSError) as exc:
            self.close()
            raise LinkError(f"CAN receive on {self.port} failed: {exc}") from exc

    def wait(self, timeout: float) -> bool:
        """Block until a CAN frame arrives (kept for :meth:`receive`) or ``timeout`` [s] passed; True
        when a frame waits (at once if one is kept already)."""
        import time
        if self._held:
            return True
        if self._bus is None:
            time.sleep(timeout)
            return False
        try:
            m = self._bus.recv(timeout=timeout)
        except Exception:  # noqa: BLE001 -- receive() reports the failure
            return False
        if m is not None:
            self._held.append(m)
        return m is not None
