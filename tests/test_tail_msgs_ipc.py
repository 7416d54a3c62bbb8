"""Every tail_msgs type published in one process arrives intact in another."""
from __future__ import annotations

import subprocess
import sys
import time
import uuid
from pathlib import Path

import rclpy
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

sys.path.insert(0, str(Path(__file__).parent))
from msg_samples import samples  # noqa: E402

QOS = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                 durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)

PUBLISHER = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
import rclpy
from msg_samples import samples
from test_tail_msgs_ipc import QOS
rclpy.init()
node = rclpy.create_node("tail_msgs_ipc_publisher")
msgs = samples()
pubs = {n: node.create_publisher(type(m), f"/{sys.argv[2]}/{n}", QOS) for n, m in msgs.items()}
for n, m in msgs.items():
    pubs[n].publish(m)
deadline = time.monotonic() + 30.0
while time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.1)
"""


def test_every_type_crosses_processes():
    prefix = "ipc_" + uuid.uuid4().hex[:8]
    child = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(Path(__file__).parent), prefix],
                             stdin=subprocess.DEVNULL)
    expected = samples()
    received: dict = {}
    rclpy.init()
    try:
        node = rclpy.create_node("tail_msgs_ipc_subscriber")
        for name, msg in expected.items():
            node.create_subscription(type(msg), f"/{prefix}/{name}",
                                     lambda m, name=name: received.setdefault(name, m), QOS)
        deadline = time.monotonic() + 25.0
        while len(received) < len(expected) and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        node.destroy_node()
    finally:
        rclpy.shutdown()
        child.kill()
        child.wait()
    assert sorted(received) == sorted(expected)
    for name, msg in expected.items():
        assert received[name] == msg, f"{name} changed in transit: {received[name]} != {msg}"
