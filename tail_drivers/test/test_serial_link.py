"""SerialLink.send: a frame counts as sent once the port took all of it; only a port that stops
taking bytes (a stalled device, nobody reading the pty) is a loss, after ``write_timeout``."""
import ctypes
import threading
import time

import pytest
from tail_drivers.emulator.pty import PseudoTerminal
from tail_drivers.hardware.links import LinkError, SerialLink

from tail_drivers import protocol as p


def test_a_frame_written_whole_is_sent_while_another_thread_holds_the_interpreter(tmp_path):
    """A thread holding the GIL for 150 ms at a time (a C call that does not release it, as a
    long kernel does) delays the writer past its 50 ms write timeout after os.write returned:
    pyserial's own write timeout called that a failure after the bytes had gone out."""
    hold = ctypes.PyDLL(None).usleep          # PyDLL: the GIL stays held during the call
    stop = threading.Event()

    def hog():
        while not stop.is_set():
            hold(150_000)
            time.sleep(0.001)
    with PseudoTerminal(tmp_path / "tty") as pty:
        link = SerialLink(pty.device_path, write_timeout=0.05)
        link.open()
        thread = threading.Thread(target=hog, daemon=True)
        thread.start()
        try:
            seqs = [link.send(p.HelloRequest()) for _ in range(400)]   # spans several holds
        finally:
            stop.set()
            thread.join()
        frames = p.StreamDecoder().feed(b"".join(iter(pty.read, b"")))
        assert seqs == list(range(400)) and [f.seq for f in frames] == seqs
        link.close()


def test_a_port_that_stops_taking_bytes_is_lost_within_the_write_timeout(tmp_path):
    with PseudoTerminal(tmp_path / "tty") as pty:
        link = SerialLink(pty.device_path, write_timeout=0.05)
        link.open()
        frame = len(p.FrameEncoder().encode(p.HelloRequest()))
        sent, started = 0, None
        with pytest.raises(LinkError, match=r"bytes within 50 ms"):
            while sent < 10**6:              # nobody reads the master: the pty buffer fills
                started = time.monotonic()
                link.send(p.HelloRequest())
                sent += 1
        waited = time.monotonic() - started
        assert 1000 < sent * frame < 10**6     # the kernel buffered a few kB first (not one frame, not all)
        assert 0.05 <= waited < 1.0            # the last send waited its timeout, then gave up
        assert not link.is_open                # closed: the interface counts the loss and reconnects


def test_wait_answers_whether_bytes_wait(tmp_path):
    """``wait(0)`` is the direct loop's "is a frame there now?" (publishing only in its idle time)."""
    with PseudoTerminal(tmp_path / "tty") as pty:
        link = SerialLink(pty.device_path)
        assert link.wait(0.0) is False              # closed: nothing to read
        link.open()
        started = time.monotonic()
        assert link.wait(0.05) is False
        assert time.monotonic() - started >= 0.04   # waited its timeout
        pty.write(p.FrameEncoder().encode(p.HelloRequest()))
        assert link.wait(1.0) is True
        assert link.wait(0.0) is True               # still unread
        assert [f.message for f in link.receive()] == [p.HelloRequest()]
        assert link.wait(0.0) is False
        link.close()
