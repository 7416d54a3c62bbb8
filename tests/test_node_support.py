"""node_support without a graph: QoS profiles, Spec-driven parameters, lifecycle bringup, run/shutdown."""
from __future__ import annotations

import math
import signal
import subprocess
import sys
import textwrap
import time
import uuid

import numpy as np
import pytest
import rclpy
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.task import Future
from tail_control.config import USRT_CONTROL_SCHEMA, load_control_parameters
from tail_control.node_support import (
    EXIT_OK,
    EXIT_PARAMETER,
    NodeParameters,
    Setting,
    bring_down,
    bring_up,
    qos,
    state_of,
)
from tail_dynamics.params import ParameterError, parse_parameters

USRT_DEFAULTS = load_control_parameters()[1]


@pytest.fixture
def context():
    rclpy.init()
    yield
    rclpy.try_shutdown()


def test_fast_streams_best_effort_keep_last_one_with_deadline():
    p = qos.sensor(0.002)
    assert p.reliability == ReliabilityPolicy.BEST_EFFORT and p.depth == 1
    assert p.deadline.nanoseconds == qos.DEADLINE_PERIODS * 2_000_000
    assert qos.command(0.001, periods=3).deadline.nanoseconds == 3_000_000
    lock = qos.sensor(0.002, lockstep=True)
    assert lock.reliability == ReliabilityPolicy.RELIABLE and lock.deadline.nanoseconds == 0
    assert qos.REFERENCE.reliability == qos.STATUS.reliability == ReliabilityPolicy.RELIABLE
    assert qos.DESCRIPTION.durability == DurabilityPolicy.TRANSIENT_LOCAL
    with pytest.raises(ValueError):
        qos.sensor(0.0)


def test_lockstep_streams_reach_a_reader_matched_after_the_first_samples(context):
    """Lockstep streams and references are transient local: a reader created after a writer published the
    first samples still gets every one, in order (a volatile reader of the real-time profile gets none)."""
    from sensor_msgs.msg import JointState
    assert qos.sensor(0.002).durability == DurabilityPolicy.VOLATILE
    for profile in (qos.sensor(0.002, lockstep=True), qos.command(0.002, lockstep=True), qos.REFERENCE, qos.CLOCK):
        assert profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    node = rclpy.create_node(f"late_reader_{uuid.uuid4().hex[:8]}")
    topic = f"/late_{uuid.uuid4().hex[:8]}"
    try:
        pub = node.create_publisher(JointState, topic, qos.sensor(0.002, lockstep=True))
        for k in range(5):
            msg = JointState()
            msg.header.stamp.nanosec = k
            pub.publish(msg)
        got = []
        node.create_subscription(JointState, topic, lambda m: got.append(m.header.stamp.nanosec),
                                 qos.sensor(0.002, lockstep=True))
        end = time.monotonic() + 10.0
        while len(got) < 5 and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        assert got == [0, 1, 2, 3, 4]
    finally:
        node.destroy_node()


def _node(overrides=()):
    node = Node("spec_node", parameter_overrides=list(overrides))
    params = NodeParameters(node)
    params.declare_specs(USRT_CONTROL_SCHEMA, USRT_DEFAULTS, live={"K0", "K1"})
    params.declare_settings({"tail": Setting("usrt", "which tail", choices=("usrt", "r3rt")),
                             "rate": Setting(500.0, "loop rate [Hz]", low=1.0, high=10000.0)})
    return node, params


def test_defaults_are_the_loader_values_and_descriptors_carry_units(context):
    node, params = _node()
    got = params.values(USRT_CONTROL_SCHEMA)
    assert got == {k: getattr(USRT_DEFAULTS, k) for k in USRT_CONTROL_SCHEMA}
    d = node.describe_parameter("T_max")
    assert "[N]" in d.description and d.read_only
    assert d.floating_point_range[0].from_value == 0.0 and math.isinf(d.floating_point_range[0].to_value)
    assert not node.describe_parameter("K0").read_only
    assert "[1/s^2]" in node.describe_parameter("K0").description
    node.destroy_node()


@pytest.mark.parametrize("name, value, words", [
    ("K0", [225.0, -1.0, 225.0, 225.0], "must be positive"),
    ("K0", [225.0, 225.0], "must have shape (4,)"),
    ("T_max", float("nan"), "must be finite"),
    ("set_hysteresis", -0.1, "must be non-negative"),
    ("control_period", 1, "wrong type"),
    ("tail", "xyz", "must be one of"),
    ("rate", 0.5, "must lie in [1.0, 10000.0]"),
])
def test_bad_start_value_names_the_parameter(context, name, value, words):
    with pytest.raises(ParameterError) as err:
        _node([Parameter(name, value=value)])
    assert f"parameter '{name}'" in str(err.value) and words in str(err.value)


def test_ros_rejects_what_the_loader_rejects(context):
    """The same values refused by parse_parameters (the YAML loader) are refused as live changes."""
    node, params = _node()
    raw = {k: [list(v) if isinstance(v, tuple) else v, "1/s^2" if k == "K0" else
               {"K1": "1/s", "T_max": "N", "set_hysteresis": "N"}.get(k, "s")]
           for k, v in params.values(USRT_CONTROL_SCHEMA).items()}
    changes = []
    params.on_change(changes.append)
    for bad in ([0.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, float("inf")]):
        with pytest.raises(ParameterError):
            parse_parameters({**raw, "K0": [bad, "1/s^2"]}, USRT_CONTROL_SCHEMA)
        result = node.set_parameters([Parameter("K0", value=bad)])[0]
        assert not result.successful and "parameter 'K0'" in result.reason
    assert np.allclose(params.get("K0"), USRT_DEFAULTS.K0) and changes == []
    assert node.set_parameters([Parameter("K0", value=[100.0] * 4)])[0].successful
    assert changes == [{"K0": [100.0] * 4}] or np.allclose(changes[0]["K0"], 100.0)
    assert not node.set_parameters([Parameter("T_max", value=500.0)])[0].successful   # read-only
    node.destroy_node()


class _Managed(LifecycleNode):
    def __init__(self):
        super().__init__("managed")
        self.calls = []

    def on_configure(self, state):
        self.calls.append("configure")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):
        self.calls.append("activate")
        return super().on_activate(state)

    def on_deactivate(self, state):
        self.calls.append("deactivate")
        return super().on_deactivate(state)


def test_bring_up_and_down_walk_the_lifecycle(context):
    node = _Managed()
    bring_up(node)
    assert state_of(node) == "active"
    bring_down(node)
    assert state_of(node) == "finalized" and node.calls == ["configure", "activate", "deactivate"]
    node.destroy_node()


CHILD = textwrap.dedent(r"""
    import sys, pathlib
    from rclpy.node import Node
    from tail_control.node_support import NodeParameters, Setting, run
    out = pathlib.Path(sys.argv[1])

    class Safe(Node):
        def __init__(self, name="safe_node"):
            super().__init__(name)
            NodeParameters(self).declare_settings({"gain": Setting(1.0, "a gain", low=0.0, high=10.0)})
            self.create_timer(0.01, lambda: out.write_text("spinning"))

        def safe_stop(self):
            out.write_text(out.read_text() + "|safe command sent by " + self.get_name())

    # two nodes composed on one executor; both get their safe_stop
    sys.exit(run([Safe, lambda: Safe("second_node")], sys.argv[2:]))
""")


def _spinning_child(code: str, out, *args: str) -> subprocess.Popen:
    """``code`` run as a node process (argv: ``out``, ``args``, then ROS arguments), once it wrote "spinning" to
    ``out``."""
    child = subprocess.Popen([sys.executable, "-c", code, str(out), *args, "--ros-args"], stderr=subprocess.PIPE,
                             text=True)
    end = time.monotonic() + 30
    while not (out.exists() and out.read_text() == "spinning") and time.monotonic() < end:
        time.sleep(0.05)
    return child


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_cleanly_after_the_safe_command(tmp_path, sig):
    out = tmp_path / "state"
    child = _spinning_child(CHILD, out)
    child.send_signal(sig)
    _, err = child.communicate(timeout=20)
    assert child.returncode == EXIT_OK, err
    assert out.read_text().split("|")[1:] == ["safe command sent by second_node", "safe command sent by safe_node"]


def test_bad_parameter_file_exits_2_naming_the_parameter(tmp_path):
    params = tmp_path / "bad.yaml"
    params.write_text("safe_node:\n  ros__parameters:\n    gain: 12.5\n")
    out = tmp_path / "state"
    child = subprocess.run([sys.executable, "-c", CHILD, str(out), "--ros-args",
                            "--params-file", str(params)], check=False, capture_output=True, text=True, timeout=30)
    assert child.returncode == EXIT_PARAMETER
    assert "parameter 'gain'" in child.stderr and "12.5" in child.stderr
    assert not out.exists()


LIFECYCLE_CHILD = textwrap.dedent(r"""
    import sys, pathlib
    from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
    from tail_control.node_support import LIFECYCLE_SETTINGS, NodeParameters, run
    out = pathlib.Path(sys.argv[1])

    class Hardware(LifecycleNode):
        def __init__(self):
            super().__init__("hardware_node")
            NodeParameters(self).declare_settings(LIFECYCLE_SETTINGS)

        def on_activate(self, state):
            out.write_text("active")
            return super().on_activate(state)

        def on_deactivate(self, state):
            out.write_text("safe command, then disabled")
            return super().on_deactivate(state)

    sys.exit(run([Hardware], sys.argv[2:]))
""")


def _bring_up_remote(tmp_path, wrap=None):
    """Start LIFECYCLE_CHILD, bring it up through a LifecycleClient (its service clients wrapped by ``wrap``),
    SIGTERM it; returns the bring-up's wall time [s].  Asserts what holds whatever the transport did."""
    from lifecycle_msgs.msg import State
    from tail_control.node_support import LifecycleClient
    out = tmp_path / "state"
    ns = f"/lc_{uuid.uuid4().hex[:8]}"
    child = subprocess.Popen([sys.executable, "-c", LIFECYCLE_CHILD, str(out), "--ros-args", "-r", f"__ns:={ns}"],
                             stderr=subprocess.PIPE, text=True)
    helper = rclpy.create_node("bringup_test")
    try:
        client = LifecycleClient(helper)
        if wrap is not None:
            real = client._client
            client._client = lambda *args: wrap(args[1], real(*args))
        start = time.monotonic()
        assert client.state(f"{ns}/hardware_node", 20.0) == State.PRIMARY_STATE_UNCONFIGURED
        client.bring_up(f"{ns}/hardware_node", 20.0)
        took = time.monotonic() - start
        assert client.state(f"{ns}/hardware_node") == State.PRIMARY_STATE_ACTIVE and out.read_text() == "active"
    finally:
        helper.destroy_node()
        child.send_signal(signal.SIGTERM)
        _, err = child.communicate(timeout=20)
    assert child.returncode == EXIT_OK, err
    assert out.read_text() == "safe command, then disabled"
    return took


def test_remote_bringup_then_sigterm_deactivates(tmp_path, context):
    """lifecycle_bringup's client configures + activates a node in another process; SIGTERM deactivates it."""
    _bring_up_remote(tmp_path)


class LossyClient:
    """A service client whose requests follow a plan: 'lose_request' (never sent, never answered),
    'lose_answer' (sent, the node acts, its answer never reaches the caller), then delivered."""

    def __init__(self, client, plan):
        self.client, self.plan, self.sent = client, list(plan), 0

    def wait_for_service(self, timeout_sec):
        return self.client.wait_for_service(timeout_sec=timeout_sec)

    def call_async(self, request):
        how = self.plan.pop(0) if self.plan else "deliver"
        if how == "lose_request":
            return Future()
        self.sent += 1
        future = self.client.call_async(request)
        return Future() if how == "lose_answer" else future

    def remove_pending_request(self, future):
        self.client.remove_pending_request(future)


def test_remote_bringup_asks_again_after_a_lost_request_or_answer(tmp_path, context):
    """A lost get_state is asked again; a lost configure request is sent again once get_state shows the node
    still unconfigured; a lost activate answer is not repeated (get_state shows it active): each loss costs
    one ASK_AGAIN_AFTER, the node sees configure and activate exactly once each."""
    from lifecycle_msgs.srv import GetState
    from tail_control.node_support.lifecycle import ASK_AGAIN_AFTER
    plans = {GetState: ["lose_request"], "change_state": ["lose_request", "deliver", "lose_answer"]}
    made = {}

    def wrap(kind, client):
        key = kind if kind is GetState else "change_state"
        return made.setdefault(key, LossyClient(client, plans[key]))

    took = _bring_up_remote(tmp_path, wrap)
    assert made["change_state"].sent == 2 and not made["change_state"].plan
    assert made[GetState].sent >= 4 and not made[GetState].plan
    assert 3 * ASK_AGAIN_AFTER <= took < 3 * ASK_AGAIN_AFTER + 15.0


def test_stop_spinning_ends_a_spinning_thread_before_destroying_its_nodes(monkeypatch):
    """A node spun on a thread of its own with a busy timer and a subscription: stop_spinning shuts the
    executor down, the thread ends, then the nodes and the context go; nothing raises on the thread."""
    import threading

    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Empty
    from tail_control.node_support import stop_spinning

    raised = []
    monkeypatch.setattr(threading, "excepthook", lambda args: raised.append(args.exc_value))
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node(f"spun_{uuid.uuid4().hex[:8]}", context=ctx)
    pub = node.create_publisher(Empty, "/spun", 10)
    ticks = []
    node.create_timer(0.001, lambda: (ticks.append(1), pub.publish(Empty())))
    node.create_subscription(Empty, "/spun", lambda _: None, 10)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin)
    spin.start()
    end = time.monotonic() + 30.0
    while len(ticks) < 20 and time.monotonic() < end:
        time.sleep(0.01)
    assert len(ticks) >= 20                              # spinning: the timer ran
    stop_spinning(executor, spin, [node], ctx)
    assert not spin.is_alive() and not ctx.ok() and raised == []


HANGING_CHILD = textwrap.dedent(r"""
    import sys, pathlib, time
    from rclpy.node import Node
    from tail_control.node_support import run, runner
    out, where = pathlib.Path(sys.argv[1]), sys.argv[2]
    runner.STOP_GRACE = 1.0

    class Stuck(Node):
        def __init__(self):
            super().__init__("stuck_node")
            self.create_timer(0.01, lambda: out.write_text("spinning"))

        def safe_stop(self):          # a stop that never ends (as a hung transport call would)
            if where == "stop":
                time.sleep(600)

    code = run([Stuck], sys.argv[3:])
    time.sleep(600)                   # an exit that never ends (as a hung destructor at interpreter exit would)
    sys.exit(code)
""")


@pytest.mark.parametrize("where, frame", [("stop", "in safe_stop"), ("exit", "in <module>")])
def test_a_stop_or_exit_that_hangs_ends_the_process_with_its_tracebacks(tmp_path, where, frame):
    """The runner's stop deadline (runner module doc, step 6): a node stuck in its own shutdown, or in
    its exit after a clean stop (the deadline stays armed after run returns), ends STOP_GRACE after the
    stop began, exit code 1, the stuck thread's traceback in its stderr."""
    child = _spinning_child(HANGING_CHILD, tmp_path / "state", where)
    child.send_signal(signal.SIGTERM)
    stopped = time.monotonic()
    _, err = child.communicate(timeout=60)
    assert child.returncode == 1, err
    assert 1.0 <= time.monotonic() - stopped < 30.0      # the 1 s grace, not the 600 s sleep
    assert "Timeout" in err and frame in err, err


BLOCKED_CHILD = textwrap.dedent(r"""
    import sys, pathlib, time
    from rclpy.node import Node
    from tail_control.node_support import run
    out = pathlib.Path(sys.argv[1])

    class Blocked(Node):
        def __init__(self):
            super().__init__("blocked_node")
            self.create_timer(0.01, self.tick)

        def tick(self):
            out.write_text("spinning")
            time.sleep(3.0)           # the main thread blocked in C: no Python signal handler runs meanwhile

    sys.exit(run([Blocked], sys.argv[2:]))
""")


def test_sigusr1_writes_every_threads_traceback_and_the_node_goes_on(tmp_path):
    """The runner's SIGUSR1 (module doc): answered below the interpreter while the main thread sits in a
    blocking call, the node keeps running and still stops cleanly on SIGTERM afterwards."""
    out = tmp_path / "state"
    child = _spinning_child(BLOCKED_CHILD, out)
    child.send_signal(signal.SIGUSR1)
    time.sleep(0.5)
    assert child.poll() is None                          # not ended by SIGUSR1
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=60)
    assert child.returncode == EXIT_OK, err
    assert "Current thread" in err and "in tick" in err, err   # written while tick slept, before the SIGTERM
