"""Deterministic sample messages of every tail_msgs type, shared by the IPC test and its publisher."""
from __future__ import annotations

from geometry_msgs.msg import Vector3
from tail_msgs.msg import (ActuatorCommand, ControllerStatus, R3rtEncoderFrame, TailReference,
                           UsrtSensorFrame)


def _stamp(msg, sec: int, frame: str):
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = 123456789
    msg.header.frame_id = frame
    return msg


def samples() -> dict:
    """One message per type with every field set to a distinct, non-default value."""
    usrt = _stamp(UsrtSensorFrame(), 11, "usrt_base")
    usrt.sequence = 4_000_000_000
    usrt.distances = [0.020 + 1e-4 * k for k in range(12)]
    usrt.gyros = [Vector3(x=0.1 * i, y=-0.2 * i, z=0.3 + i) for i in range(7)]

    r3rt = _stamp(R3rtEncoderFrame(), 12, "r3rt_base")
    r3rt.sequence = 77
    r3rt.encoder_counts = [0, 511, 1023]
    r3rt.speed_voltages = [-3.5, 0.0, 2.25]

    cmd = _stamp(ActuatorCommand(), 13, "usrt_base")
    cmd.tail = "usrt"
    cmd.mode = ActuatorCommand.MODE_CABLE_TENSION
    cmd.values = [5.0, 6.5, 7.25, 8.0, 9.5, 10.75]

    ref = _stamp(TailReference(), 14, "usrt_base")
    ref.tail = "usrt"
    ref.space = TailReference.SPACE_REDUCED
    ref.position = [0.1, -0.2, 0.3, -0.4]
    ref.velocity = [1.0, 2.0, -3.0, 4.0]
    ref.acceleration = [-10.0, 20.0, 30.0, -40.0]

    status = _stamp(ControllerStatus(), 15, "r3rt_base")
    status.tail = "r3rt"
    status.status = ControllerStatus.STATUS_FALLBACK_INFEASIBLE
    status.active_cable_set = 255
    status.tensions = [1.5, 2.5]
    status.tracking_error = [1e-3, -2e-3, 3e-3]
    status.compute_time = 8.5e-5
    return {type(m).__name__: m for m in (usrt, r3rt, cmd, ref, status)}
