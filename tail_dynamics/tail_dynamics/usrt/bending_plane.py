"""Bending-plane coordinates of a joint and of a segment (Eqs. 6.60, 6.95-6.96).

One joint: the link z axis seen from the previous link is
``R_Z(kappa) R_Y(beta) z = R_Y(phi) R_X(theta) z`` (Eqs. 6.95-6.96), i.e.
``(cos k sin b, sin k sin b, cos b) = (sin phi cos theta, -sin theta, cos phi cos theta)``.
For (phi, theta) in [-90, 90] deg and beta in [0, 180) deg each side is the
unique solution of the other; kappa is undefined at beta = 0 (returned as 0).

A segment of three equal joints (Eq. 6.60): bending plane angle xi and
segment bend chi (chi/3 per joint) versus net pitch psi and net yaw eta
(psi/3, eta/3 per joint); domains xi in [-180, 180], chi in [0, 3 beta_lim],
psi, eta in [-3 beta_lim, 3 beta_lim].

All functions take and return radians and broadcast over arrays.
"""
from __future__ import annotations

import numpy as np

from .params import JOINTS_PER_SEGMENT, UsrtModel


def bending_plane_to_pitch_yaw(kappa, beta):
    """(phi, theta) of one joint from bending-plane angle kappa and bending angle beta (Eq. 6.96)."""
    kappa, beta = np.asarray(kappa, dtype=float), np.asarray(beta, dtype=float)
    if np.any(beta < 0) or np.any(beta >= np.pi / 2):
        raise ValueError("bending_plane_to_pitch_yaw: beta must lie in [0, 90) deg")
    sb = np.sin(beta)
    phi = np.arctan2(np.cos(kappa) * sb, np.cos(beta))
    theta = -np.arcsin(np.clip(np.sin(kappa) * sb, -1.0, 1.0))
    return phi, theta


def pitch_yaw_to_bending_plane(phi, theta):
    """(kappa, beta) of one joint from its pitch and yaw angles (inverse of Eq. 6.96)."""
    phi, theta = np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)
    if np.any(np.abs(phi) > np.pi / 2) or np.any(np.abs(theta) > np.pi / 2):
        raise ValueError("pitch_yaw_to_bending_plane: phi and theta must lie in [-90, 90] deg")
    zx, zy, zz = np.sin(phi) * np.cos(theta), -np.sin(theta), np.cos(phi) * np.cos(theta)
    beta = np.arctan2(np.hypot(zx, zy), zz)
    kappa = np.where(beta > 0, np.arctan2(zy, zx), 0.0)
    return kappa, beta


def _check_segment_range(model: UsrtModel, name: str, values, signed: bool):
    lim = JOINTS_PER_SEGMENT * model.beta_lim
    v = np.asarray(values, dtype=float)
    low = -lim if signed else 0.0
    if np.any(v < low - 1e-12) or np.any(v > lim + 1e-12):
        raise ValueError(f"USRT bending plane: {name} must lie in [{np.degrees(low):.0f}, "
                         f"{np.degrees(lim):.0f}] deg (3 beta_lim), got {np.degrees(v)} deg")


def segment_bend_to_net_angles(model: UsrtModel, xi, chi):
    """(psi, eta) of a segment from bending plane xi and segment bend chi (Eq. 6.60)."""
    _check_segment_range(model, "chi", chi, signed=False)
    phi, theta = bending_plane_to_pitch_yaw(xi, np.asarray(chi, dtype=float) / JOINTS_PER_SEGMENT)
    return JOINTS_PER_SEGMENT * phi, JOINTS_PER_SEGMENT * theta


def net_angles_to_segment_bend(model: UsrtModel, psi, eta):
    """(xi, chi) of a segment from its net pitch psi and net yaw eta (Eq. 6.60)."""
    _check_segment_range(model, "psi", psi, signed=True)
    _check_segment_range(model, "eta", eta, signed=True)
    xi, beta = pitch_yaw_to_bending_plane(np.asarray(psi, dtype=float) / JOINTS_PER_SEGMENT,
                                          np.asarray(eta, dtype=float) / JOINTS_PER_SEGMENT)
    return xi, JOINTS_PER_SEGMENT * beta
