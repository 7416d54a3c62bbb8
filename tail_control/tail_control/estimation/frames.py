"""Raw sensor frames as plain data, mirroring ``tail_msgs/msg/R3rtEncoderFrame`` and ``UsrtSensorFrame``.

The estimators consume these so that they run without ROS; a node copies the
message fields into them one to one.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class R3rtEncoderFrame:
    """One R3RT sample (section 7.1.1).

    stamp [s]; sequence: MCU frame counter; encoder_counts (3,): roll, spool 1,
    spool 2 (MA3 10-bit); speed_voltages (3,) [V]: ESCON analog speed outputs of
    the roll, segment 1 and segment 2 motors.
    """

    stamp: float
    sequence: int
    encoder_counts: np.ndarray
    speed_voltages: np.ndarray


@dataclass(frozen=True)
class UsrtSensorFrame:
    """One USRT sample (section 7.1.2).

    stamp [s]; sequence: MCU frame counter; distances (12,) [m]: joint j sensor
    m at index 2(j-1) + (m-1) (Eqs. 7.1-7.4); gyros (7, 3) [rad/s]: angular rate
    of links 0..6, each in its own link frame (Eq. 7.13).
    """

    stamp: float
    sequence: int
    distances: np.ndarray
    gyros: np.ndarray
