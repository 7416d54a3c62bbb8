"""The R3RT as a plain 13-joint Pinocchio chain, the independent reference for tests and benchmark.

Joint 0 revolute about z at p_T0,jnt; joint 1 revolute about y at p_01,jnt in
link 0's frame; joints 2..12 revolute about y, L_JJ along the previous link's
z axis (Eqs. 6.6-6.9).  Link inertias as in Table 6.1, gravity along -x
(Eq. 6.25).  The gear coupling is not modelled in Pinocchio; reduced terms are
G^T (.) G with :func:`~.params.gear_coupling`.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from .params import N_LINKS, R3rtModel


def build_pinocchio_chain(model: R3rtModel) -> pin.Model:
    """pinocchio.Model of links 0..12 (the rigid housing is the fixed universe)."""
    pm = pin.Model()
    parent = pm.addJoint(0, pin.JointModelRZ(), pin.SE3(np.eye(3), model.p_T0_jnt.copy()), "joint_0")
    pm.appendBodyToJoint(parent, pin.Inertia(model.m_0, model.p_0_JC.copy(), np.diag(model.I_0)),
                         pin.SE3.Identity())
    for j in range(1, N_LINKS):
        offset = model.p_01_jnt.copy() if j == 1 else np.array([0.0, 0.0, model.L_JJ])
        parent = pm.addJoint(parent, pin.JointModelRY(), pin.SE3(np.eye(3), offset), f"joint_{j}")
        pm.appendBodyToJoint(parent, pin.Inertia(model.m_link, np.array([0.0, 0.0, model.L_JC]),
                                                 np.diag(model.I_link)), pin.SE3.Identity())
    pm.gravity.linear = np.array([-model.gravity, 0.0, 0.0])
    return pm
