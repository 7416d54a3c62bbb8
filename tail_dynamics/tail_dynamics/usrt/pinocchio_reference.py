"""The USRT's rigid-body chain as a Pinocchio model: the independent reference of the
tests (mass matrix, Coriolis, gravity, joint wrenches) and of the benchmark.

Per universal joint (Eq. 6.43): a revolute joint about y (pitch) placed at the
joint center, then one about x (yaw) at the same point carrying link j
(mass at ``L_JC`` along its z axis, principal inertia ``I_link``).  Gravity
acts along -x_T (Eq. 6.73).  Pinocchio orders the velocity as
(pitch_1, yaw_1, pitch_2, ...); ``PIN_ORDER`` maps it to ours.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .params import N_JOINTS, UsrtModel

#: Pinocchio joint order (pitch_1, yaw_1, pitch_2, ...) as indices into q = [phi_1..6, theta_1..6].
PIN_ORDER = np.array([i for j in range(N_JOINTS) for i in (j, N_JOINTS + j)])


def pinocchio_chain(m: UsrtModel) -> pin.Model:
    """Pinocchio model of the 12-joint chain of links 1..6 (link 0 is the fixed base)."""
    model = pin.Model()
    parent = 0
    for j in range(N_JOINTS):
        offset = m.p_01_jnt if j == 0 else np.array([0.0, 0.0, m.L_JJ])
        jp = model.addJoint(parent, pin.JointModelRY(), pin.SE3(np.eye(3), offset), f"pitch_{j + 1}")
        jy = model.addJoint(jp, pin.JointModelRX(), pin.SE3.Identity(), f"yaw_{j + 1}")
        inertia = pin.Inertia(m.m_link[j], np.array([0.0, 0.0, m.L_JC]), np.diag(m.I_link[j]))
        model.appendBodyToJoint(jy, inertia, pin.SE3.Identity())
        parent = jy
    model.gravity.linear = np.array([-m.gravity, 0.0, 0.0])
    return model
