"""Fuzz cases for the C firmware core built with -fsanitize=address,undefined.

Not collected by pytest: test_firmware_sanitized.py runs this file in a subprocess with the
sanitizer runtime preloaded, so that any out-of-bounds access or undefined behaviour aborts
the process and fails the test.  Every input is copied into a buffer of exactly its size from
the sanitizer's malloc, so reading one byte past it is caught.

    python sanitized_fuzz.py [decode|stream|core ...] [--examples N]
"""

import argparse
import ctypes as C
import math
import sys

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from protocol_strategies import damaged_streams, f32, messages, u16, u32
from tail_drivers.firmware_host import CDecoder, CMsg, load_library

from tail_drivers import protocol as p

LIB = load_library()
LIBC = C.CDLL(None)
LIBC.malloc.restype, LIBC.malloc.argtypes = C.c_void_p, [C.c_size_t]
LIBC.free.argtypes = [C.c_void_p]
VALID_CODES = {0, -1, -2, -3, -4, -5}


class Exact:
    """`data` in a malloc'ed buffer of exactly len(data) bytes (at least 1)."""

    def __init__(self, data: bytes):
        self.size = len(data)
        self.ptr = LIBC.malloc(max(1, self.size))
        C.memmove(self.ptr, data, self.size)

    def __enter__(self):
        return C.cast(self.ptr, C.c_char_p)

    def __exit__(self, *exc):
        LIBC.free(self.ptr)


junk = st.binary(max_size=700)
frames = st.tuples(messages, u32).map(lambda ms: p.encode_frame(*ms))
blocks = st.one_of(junk, frames.map(lambda w: w[1:-1]),
                   st.tuples(frames, st.integers(0, 400)).map(lambda t: t[0][1 : 1 + t[1]]))


def case_decode(examples):
    @settings(max_examples=examples, database=None, deadline=None)
    @given(blocks)
    @example(b"\x02")            # a COBS code one past the end: always tried, random blocks found it in 300 only mostly
    def run(block):
        seq, msg = C.c_uint32(), CMsg()
        with Exact(block) as buf:
            assert LIB.tf_host_decode(buf, len(block), C.byref(seq), C.byref(msg)) in VALID_CODES

    run()


def case_stream(examples):
    @settings(max_examples=examples, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.one_of(junk, damaged_streams().map(lambda case: case[0])))
    def run(wire):
        decoder = C.cast(LIBC.malloc(C.sizeof(CDecoder)), C.POINTER(CDecoder))
        LIB.tf_host_decoder_init(decoder)
        cap = len(wire) // 8 + 1
        seqs, msgs = LIBC.malloc(4 * cap), LIBC.malloc(C.sizeof(CMsg) * cap)
        with Exact(wire) as buf:
            n = LIB.tf_host_decoder_feed(decoder, buf, len(wire), C.cast(seqs, C.POINTER(C.c_uint32)),
                                         C.cast(msgs, C.POINTER(CMsg)), cap)
        assert n <= cap
        for ptr in (seqs, msgs, C.cast(decoder, C.c_void_p).value):
            LIBC.free(ptr)

    run()


# Configurations that are mostly valid (so that the core reaches ACTIVE), plus any float at all.
any_f32 = st.floats(width=32)
good_motor = st.builds(p.MotorConfig, st.sampled_from(p.MotorMode), st.floats(0.125, 5.0, width=32),
                       st.just(15.0), st.floats(0.0078125, 20.0, width=32), st.floats(1.0, 500.0, width=32),
                       st.just(15.0), st.just(500.0))
wild_motor = st.builds(p.MotorConfig, st.sampled_from(p.MotorMode), *[any_f32] * 6)


@st.composite
def core_plans(draw):
    """A tail kind and a list of actions; often starting with a valid configuration and
    ENABLE, so that set points, the watchdog and the I^2 t budget are exercised too."""
    kind = draw(st.sampled_from([p.TailKind.R3RT, p.TailKind.USRT]))
    n = 3 if kind == p.TailKind.R3RT else 6
    good_config = st.builds(p.Configure, st.integers(1, 100), st.sampled_from([0, 100, 1000, 2000]),
                            st.lists(good_motor, min_size=n, max_size=n).map(tuple))
    commands = st.one_of(
        good_config,
        st.builds(p.Configure, st.integers(1, 100), st.sampled_from([0, 1000]),
                  st.lists(st.one_of(good_motor, wild_motor), min_size=n, max_size=n).map(tuple)),
        st.builds(p.Configure, u16, u16, st.lists(wild_motor, max_size=6).map(tuple)),
        st.builds(p.Setpoint, u32, st.lists(st.one_of(f32, any_f32), min_size=n, max_size=n).map(tuple)),
        st.builds(p.Setpoint, u32, st.lists(any_f32, max_size=6).map(tuple)),
        st.sampled_from([p.Enable(), p.Disable(), p.EStop(), p.Clear(), p.HelloRequest()]),
        messages,
    )
    prefix = [("send", draw(good_config)), ("send", p.Enable())] if draw(st.booleans()) else []
    plan = draw(st.lists(st.one_of(
        commands.map(lambda m: ("send", m)),
        st.lists(st.one_of(f32, any_f32), min_size=n, max_size=n).map(lambda v: ("send", p.Setpoint(0, tuple(v)))),
        junk.map(lambda b: ("bytes", b)),
        st.integers(1, 80).map(lambda k: ("run", k)),
        st.builds(lambda ready, link: ("sensors", ready, link), st.integers(0, 255), st.booleans()),
    ), max_size=40))
    return int(kind), prefix + plan


def case_core(examples):
    size = LIB.tf_host_sizeof()
    out_cap = 1 << 16

    @settings(max_examples=examples, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(core_plans())
    def run(case):
        kind, plan = case
        host, out = LIBC.malloc(size), LIBC.malloc(out_cap)
        try:
            assert LIB.tf_host_init(host, kind, 0) == 0
            encoder, decoder = p.FrameEncoder(), p.StreamDecoder()
            n = LIB.tf_host_n_motors(host)
            for action in plan:
                if action[0] == "send":
                    data = encoder.encode(action[1])
                elif action[0] == "bytes":
                    data = action[1]
                else:
                    data = b""
                if action[0] == "run":
                    LIB.tf_host_run(host, action[1], 1000)
                elif action[0] == "sensors":
                    sensors = LIB.tf_host_sensors(host).contents
                    sensors.driver_ready, sensors.link_ok = action[1], int(action[2])
                with Exact(data) as buf:
                    LIB.tf_host_receive(host, buf, len(data))
                check_outputs(host, n)
                got = LIB.tf_host_take_tx(host, out, out_cap)
                decoder.feed(C.string_at(out, got))
                assert decoder.counters.dropped == 0, decoder.last_error  # the MCU only sends good frames
        finally:
            LIBC.free(host)
            LIBC.free(out)

    run()


def check_outputs(host, n):
    state, power = LIB.tf_host_state(host), LIB.tf_host_power(host)
    assert state in (0, 1, 2, 3)
    assert not power or state == p.State.ACTIVE
    for i in range(n):
        fraction, applied = LIB.tf_host_fraction(host, i), LIB.tf_host_applied(host, i)
        assert math.isfinite(fraction) and abs(fraction) <= 1.0 + 1e-6 and math.isfinite(applied)
        assert power or fraction == 0.0


def case_link(examples):
    """The R3RT slave's link decoder and command handling, fed damaged and wild commands."""
    size = LIB.tf_host_slave_sizeof()
    link_frames = st.builds(lambda power, fractions, seq: (power, fractions, seq), st.integers(0, 255),
                            st.lists(any_f32, min_size=0, max_size=6), u32)

    @settings(max_examples=examples, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.lists(st.one_of(junk.map(lambda b: ("bytes", b)), link_frames.map(lambda f: ("frame", f))),
                    max_size=20), st.integers(0, 7))
    def run(plan, flip):
        host, master, out = LIBC.malloc(size), LIBC.malloc(LIB.tf_host_master_link_sizeof()), LIBC.malloc(128)
        try:
            LIB.tf_host_slave_init(host, 3)
            LIB.tf_host_master_link_init(master, 3)
            command = LIB.tf_host_master_link_command(master).contents
            for kind, item in plan:
                if kind == "frame":
                    power, fractions, _ = item
                    command.power, command.n_motors = power, len(fractions)
                    command.fraction[: len(fractions)] = fractions
                    n = LIB.tf_host_master_link_poll(master, out, 128)
                    data = bytearray(C.string_at(out, n))
                    data[len(data) // 2] ^= 1 << flip if flip < 4 else 0
                    data = bytes(data)
                else:
                    data = item
                with Exact(data) as buf:
                    LIB.tf_host_slave_receive(host, buf, len(data))
                LIB.tf_host_slave_run(host, 1, 1000)
                reply = C.create_string_buffer(4096)
                got = LIB.tf_host_slave_take_tx(host, reply, 4096)
                with Exact(reply.raw[:got]) as buf:
                    LIB.tf_host_master_link_receive(master, buf, got, 0)
                for i in range(3):
                    f = LIB.tf_host_slave_fraction(host, i)
                    assert -1.0 <= f <= 1.0
                    assert LIB.tf_host_slave_power(host) or f == 0.0
        finally:
            for ptr in (host, master, out):
                LIBC.free(ptr)

    run()


CASES = {"decode": case_decode, "stream": case_stream, "core": case_core, "link": case_link}

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("cases", nargs="*", default=list(CASES))
    parser.add_argument("--examples", type=int, default=200)
    args = parser.parse_args()
    for name in args.cases:
        CASES[name](args.examples)
        print(f"sanitized_fuzz: {name}: {args.examples} examples passed", flush=True)
    sys.exit(0)
