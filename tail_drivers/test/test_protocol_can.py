"""The protocol over CAN: segmentation and reassembly (hypothesis), damaged transfers counted,
and the firmware core driven over python-can's virtual bus."""

import math

import can
import pytest
from firmware_session import motor
from hypothesis import given, settings
from hypothesis import strategies as st
from protocol_strategies import messages
from tail_drivers.firmware_host import FirmwareHost
from tail_drivers.protocol.can import CanDecoder, CanEncoder, can_id, can_segments

from tail_drivers import protocol as p


@settings(max_examples=300, deadline=None)  # no per-example time limit: the machine is shared
@given(messages, st.integers(0, 0xFFFFFFFF), st.integers(0, 15))
def test_every_message_crosses_can(message, seq, node):
    segments = can_segments(message, seq, node)
    transfer = p.pack_frame(message, seq)
    assert len(segments) == math.ceil(len(transfer) / 7)
    assert all(ident == message.TYPE << 4 | node for ident, _ in segments)
    assert all(len(data) == 8 for _, data in segments[:-1]) and 2 <= len(segments[-1][1]) <= 8
    assert [d[0] & 0x3F for _, d in segments] == list(range(len(segments)))
    assert [bool(d[0] & 0x80) for _, d in segments] == [False] * (len(segments) - 1) + [True]
    decoder = CanDecoder(node)
    got = [decoder.feed_raw(ident, data) for ident, data in segments]
    assert got[:-1] == [None] * (len(segments) - 1) and got[-1] == p.Frame(seq, message)


def test_identifiers_put_estop_first_and_bus_budget_of_protocol_md():
    ids = {t: can_id(t, 3) for t in p.MsgType}
    assert min(ids, key=ids.get) == p.MsgType.ESTOP
    assert ids[p.MsgType.SETPOINT] < ids[p.MsgType.TELEMETRY]
    usrt = p.Telemetry(0, 0, p.State.ACTIVE, p.Status.NONE, p.Fault.NONE, 0, 0,
                       (p.MotorTelemetry(0, 0.0, 0.0, 0.0),) * 6, (0.0,) * 12, (0.0,) * 21)
    r3rt = p.Telemetry(0, 0, p.State.ACTIVE, p.Status.NONE, p.Fault.NONE, 0, 0,
                       (p.MotorTelemetry(0, 0.0, 0.0, 0.0),) * 3)
    counts = [len(can_segments(m, 0, 0)) for m in (usrt, p.Setpoint(0, (0.0,) * 6), r3rt, p.Setpoint(0, (0.0,) * 3))]
    assert counts == [37, 6, 11, 4]


def _interleaved_segments():
    a = can_segments(p.Setpoint(1, (1.0, 2.0, 3.0)), 5, 2)
    b = can_segments(p.Configure(50, 1000, (motor(),) * 3), 6, 2)
    return a, b


def test_transfers_of_different_identifiers_interleave():
    a, b = _interleaved_segments()
    decoder = CanDecoder(2)
    mixed = [seg for pair in zip(b, a + [None] * len(b), strict=False) for seg in pair if seg]
    frames = [f for f in (decoder.feed_raw(*seg) for seg in mixed) if f]
    assert sorted(f.seq for f in frames) == [5, 6] and decoder.counters.dropped == 0


@pytest.mark.parametrize("damage", ["drop", "swap", "stray", "restart", "short", "wrong_type", "flip"])
def test_damaged_transfers_are_counted_and_the_next_one_decodes(damage):
    a, _ = _interleaved_segments()
    segs = list(a)
    if damage == "drop":
        del segs[1]
    elif damage == "swap":
        segs[1], segs[2] = segs[2], segs[1]
    elif damage == "stray":
        segs = segs[1:]
    elif damage == "restart":
        segs = segs[:2] + segs
    elif damage == "short":
        segs[0] = (segs[0][0], segs[0][1][:5])
    elif damage == "wrong_type":
        segs = [(can_id(p.MsgType.ENABLE, 2), d) for _, d in segs]
    else:
        ident, data = segs[1]
        segs[1] = (ident, data[:3] + bytes([data[3] ^ 0x04]) + data[4:])
    decoder = CanDecoder(2)
    frames = [f for f in (decoder.feed_raw(*seg) for seg in segs) if f]
    c = decoder.counters
    good = can_segments(p.Setpoint(1, (1.0, 2.0, 3.0)), 6, 2)
    after = [f for f in (decoder.feed_raw(*seg) for seg in good) if f]
    if damage == "restart":  # the restart itself is counted, the restarted transfer decodes
        assert [f.seq for f in frames] == [5] and c.framing_errors == 1
    else:
        assert frames == [] and c.framing_errors + c.crc_errors == 1
        assert c.crc_errors == (1 if damage == "flip" else 0)
    assert [f.seq for f in after] == [6]


def test_other_nodes_and_extended_frames_are_ignored():
    decoder = CanDecoder(1)
    for ident, data in can_segments(p.Enable(), 0, 2):
        assert decoder.feed_raw(ident, data) is None
    assert decoder.feed(can.Message(arbitration_id=0x71, data=b"\x80", is_extended_id=True)) is None
    assert decoder.counters.as_dict() == p.DecoderCounters().as_dict()


def test_firmware_core_over_python_can_virtual_bus():
    """The PC talks CAN; a bridge node feeds the firmware core and puts its answers on the bus."""
    channel = "tail_drivers_test_can"
    node = 4
    with can.Bus(interface="virtual", channel=channel) as pc_bus, \
         can.Bus(interface="virtual", channel=channel) as mcu_bus:
        mcu = FirmwareHost("r3rt")
        mcu_rx, mcu_tx = CanDecoder(node), CanEncoder(node)
        serial_rx, serial_tx = p.StreamDecoder(), p.FrameEncoder()
        pc_tx, pc_rx = CanEncoder(node), CanDecoder(node)

        def bridge(ms):
            """One ms of the MCU: CAN in -> core -> CAN out."""
            while (m := mcu_bus.recv(timeout=0)) is not None:
                frame = mcu_rx.feed(m)
                if frame:
                    mcu.receive(serial_tx.encode(frame.message))
            mcu.run(ms)
            for frame in serial_rx.feed(mcu.take_output()):
                for m in mcu_tx.encode(frame.message):
                    mcu_bus.send(m)

        def pc_send(message):
            for m in pc_tx.encode(message):
                pc_bus.send(m)

        def pc_receive():
            got = []
            while (m := pc_bus.recv(timeout=0)) is not None:
                frame = pc_rx.feed(m)
                if frame:
                    got.append(frame.message)
            return got

        bridge(0)
        pc_send(p.Configure(20, 250, (motor(),) * 3))
        pc_send(p.Enable())
        bridge(1)
        pc_send(p.Setpoint(0, (20.0, -1.0, 2.5)))
        bridge(4)
        got = pc_receive()
        hello = [m for m in got if isinstance(m, p.Hello)]
        acks = [m for m in got if isinstance(m, p.Ack)]
        tel = [m for m in got if isinstance(m, p.Telemetry)]
        assert hello[0].tail_kind == p.TailKind.R3RT
        assert [(a.acked_type, a.result) for a in acks] == [(p.MsgType.CONFIGURE, p.Result.OK),
                                                            (p.MsgType.ENABLE, p.Result.OK)]
        assert [m.applied_A_or_rad_s for m in tel[-1].motors] == [15.0, -1.0, 2.5]
        assert p.Status.CLAMPED in tel[-1].status
        bridge(25)  # no set point for 20 ms: the watchdog trips, reported over CAN
        faults = [m for m in pc_receive() if isinstance(m, p.FaultReport)]
        assert [f.new_fault for f in faults] == [p.Fault.WATCHDOG] and not mcu.power
        assert pc_rx.counters.dropped == 0 and mcu_rx.counters.dropped == 0


def test_can_link_wait_answers_whether_a_frame_waits_and_keeps_it():
    from tail_drivers.hardware.links import CanLink
    channel, node = "tail_drivers_test_can_wait", 3
    link = CanLink("virtual", channel, node)
    assert link.wait(0.0) is False                  # closed
    link.open()
    with can.Bus(interface="virtual", channel=channel) as device:
        assert link.wait(0.02) is False
        for m in CanEncoder(node).encode(p.HelloRequest()):
            device.send(m)
        assert link.wait(1.0) is True
        assert link.wait(0.0) is True               # the kept frame still waits
        assert [f.message for f in link.receive()] == [p.HelloRequest()]
        assert link.wait(0.0) is False
    link.close()
