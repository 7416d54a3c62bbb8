"""USRT equations of motion (Eq. 6.41) against Pinocchio, finite differences and virtual work."""
import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from tail_dynamics.usrt import (base_wrench, cable_displacements, cable_velocities, dynamics_terms,
                                elastic_potential, forward_dynamics, gravity_potential,
                                inverse_dynamics, kinetic_energy, link_kinematics, load_usrt,
                                mass_matrix, transmission_matrix)
from tail_dynamics.usrt.base_loading import R_LC_T
from tail_dynamics.usrt.pinocchio_reference import PIN_ORDER, pinocchio_chain

MODEL = load_usrt()
RNG = np.random.default_rng(20261213)
# random states inside the joint workspace, and one with every joint beyond beta_lim
STATES = [RNG.uniform(-0.45, 0.45, 12) for _ in range(4)] + [np.full(12, 0.45)]
RATES = [RNG.uniform(-3, 3, 12) for _ in STATES]
PIN = pinocchio_chain(MODEL)
PIN_DATA = PIN.createData()


def to_ours(v):
    out = np.empty_like(v)
    out[PIN_ORDER] = v
    return out


def rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("i", range(len(STATES)))
def test_rigid_body_terms_match_pinocchio(i):
    q, qd = STATES[i], RATES[i]
    qp, vp = q[PIN_ORDER], qd[PIN_ORDER]
    Mp = pin.crba(PIN, PIN_DATA, qp)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    g_pin = pin.computeGeneralizedGravity(PIN, PIN_DATA, qp)
    cqd_pin = pin.rnea(PIN, PIN_DATA, qp, vp, np.zeros(12)) - g_pin
    t = dynamics_terms(MODEL, q, qd)
    M_ours_in_pin_order = t.M[np.ix_(PIN_ORDER, PIN_ORDER)]
    assert rel(M_ours_in_pin_order, Mp) < 1e-9
    assert rel(t.Cqd, to_ours(cqd_pin)) < 1e-9
    assert rel(t.g, to_ours(g_pin)) < 1e-9


@pytest.mark.parametrize("i", range(len(STATES)))
def test_mass_matrix_symmetric_positive_definite(i):
    M = mass_matrix(MODEL, STATES[i])
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-15)
    assert np.linalg.eigvalsh(M).min() > 0
    # kinetic energy from link velocities equals 1/2 qd^T M qd
    qd = RATES[i]
    assert kinetic_energy(MODEL, STATES[i], qd) == pytest.approx(0.5 * qd @ M @ qd, rel=1e-12)


def central_gradient(f, q, h=1e-6):
    grad = np.empty(12)
    for r in range(12):
        e = np.zeros(12)
        e[r] = h
        grad[r] = (f(q + e) - f(q - e)) / (2 * h)
    return grad


@pytest.mark.parametrize("i", range(len(STATES)))
def test_elastic_and_gravity_vectors_are_potential_gradients(i):
    q = STATES[i]
    t = dynamics_terms(MODEL, q, np.zeros(12))
    # O(h^2) central differences of energies ~1 J: error ~1e-9 of |k| ~ 1 N m
    np.testing.assert_allclose(t.k, central_gradient(lambda x: elastic_potential(MODEL, x), q),
                               rtol=0, atol=1e-7 * np.abs(t.k).max())
    np.testing.assert_allclose(t.g, central_gradient(lambda x: gravity_potential(MODEL, x), q),
                               rtol=0, atol=1e-7 * np.abs(t.g).max())


def test_joint_limit_is_engaged_in_the_checked_states():
    """Guard: the last state (beta = 36.7 deg > beta_lim) exercises the limit terms of Eq. 6.81."""
    beta = np.arccos(np.cos(STATES[-1][:6]) * np.cos(STATES[-1][6:]))
    assert np.all(beta > MODEL.beta_lim)


@pytest.mark.parametrize("i", range(len(STATES)))
def test_transmission_is_virtual_work_dual_of_cable_displacements(i):
    q = STATES[i]
    T = transmission_matrix(MODEL, q)
    for k in range(6):
        grad = central_gradient(lambda x: cable_displacements(MODEL, x)[k], q)
        np.testing.assert_allclose(T[:, k], -grad, rtol=0, atol=1e-8)
    # segment 1 cables do not act on joints 4-6 (Eq. 6.86); co-routed cables share columns there
    np.testing.assert_array_equal(T[[3, 4, 5, 9, 10, 11], :3], 0.0)
    np.testing.assert_allclose(T[[0, 1, 2, 6, 7, 8], 3:], T[[0, 1, 2, 6, 7, 8], :3], rtol=0, atol=1e-15)
    np.testing.assert_allclose(cable_velocities(MODEL, q, RATES[i]), -T.T @ RATES[i], atol=1e-14)


def test_belt_friction_attenuates_along_the_tail():
    """mu > 0: with the cable reeled in, tension across joint j is T_k exp(-mu sum of wraps)."""
    fr = dataclasses.replace(MODEL, mu_friction=0.3)
    q = np.radians(np.r_[10, 10, 10, 10, 10, 10, 5, 5, 5, 5, 5, 5])
    T0, T1 = transmission_matrix(MODEL, q), transmission_matrix(fr, q)
    ratio = T1[:6, 3] / T0[:6, 3]
    assert ratio[0] == pytest.approx(1.0)
    assert np.all(np.diff(ratio) < 0) and ratio[-1] > np.exp(-0.3 * np.pi)
    # paying cable 4 out (delta_4 rising) reverses the sense: tension grows towards the tip
    qd = -T0[:, 3] * 1.0         # d delta_4/dt = |T0[:,3]|^2 > 0
    ratio_out = transmission_matrix(fr, q, qd)[:6, 3] / T0[:6, 3]
    np.testing.assert_allclose(ratio_out, 1.0 / ratio, rtol=1e-12)


@pytest.mark.parametrize("i", range(len(STATES)))
def test_forward_and_inverse_dynamics_are_inverse(i):
    q, qd = STATES[i], RATES[i]
    u = np.array([5.0, 12.0, 3.0, 8.0, 5.0, 20.0])
    qdd = forward_dynamics(MODEL, q, qd, u)
    t = dynamics_terms(MODEL, q, qd)
    np.testing.assert_allclose(inverse_dynamics(MODEL, q, qd, qdd), t.T @ u, rtol=0,
                               atol=1e-10 * np.abs(t.T @ u).max())
    np.testing.assert_allclose(t.M @ qdd + t.Cqd + t.d + t.k + t.g, t.T @ u, rtol=0,
                               atol=1e-10 * np.abs(t.T @ u).max())


@pytest.mark.parametrize("i", range(len(STATES)))
def test_base_wrench_matches_pinocchio_joint_wrench(i):
    """Eqs. 6.90-6.91 = link 0 weight + the wrench Pinocchio's RNEA passes through joint 1."""
    q, qd = STATES[i], RATES[i]
    qdd = np.random.default_rng(i).uniform(-20, 20, 12)
    pin.rnea(PIN, PIN_DATA, q[PIN_ORDER], qd[PIN_ORDER], qdd[PIN_ORDER])
    pin.forwardKinematics(PIN, PIN_DATA, q[PIN_ORDER])   # joint placements oMi (f kept)
    f1 = PIN_DATA.oMi[1].act(PIN_DATA.f[1])     # joint-1 subtree wrench, world frame at origin
    weight0 = np.array([MODEL.m_0 * MODEL.gravity, 0, 0])
    F = f1.linear + weight0
    M = f1.angular + np.cross(MODEL.p_0_COM, weight0)
    expected = np.concatenate([R_LC_T @ F, R_LC_T @ M])
    np.testing.assert_allclose(base_wrench(MODEL, q, qd, qdd), expected, rtol=0, atol=1e-10)


def test_frames_and_positions_match_pinocchio_forward_kinematics():
    data = PIN.createData()
    q = np.random.default_rng(5).uniform(-0.5, 0.5, 12)
    pin.forwardKinematics(PIN, data, q[PIN_ORDER])
    kin = link_kinematics(MODEL, q)
    for j in range(6):
        yaw_joint = 2 * j + 2
        np.testing.assert_allclose(kin.R[j + 1], data.oMi[yaw_joint].rotation, atol=1e-14)
        np.testing.assert_allclose(kin.p_jnt[j], data.oMi[yaw_joint].translation, atol=1e-14)
        np.testing.assert_allclose(kin.p_com[j + 1], data.oMi[yaw_joint].act(np.array([0, 0, MODEL.L_JC])),
                                   atol=1e-14)
    # universal joint axes stay orthogonal (Eqs. 6.45-6.46)
    np.testing.assert_allclose(np.einsum("ij,ij->i", kin.rho, kin.gamma), 0.0, atol=1e-15)
    # beta_j is the angle between consecutive link z axes (Eq. 6.51)
    zs = kin.R[:, :, 2]
    np.testing.assert_allclose(kin.beta, np.arccos(np.einsum("ij,ij->i", zs[:-1], zs[1:])), atol=1e-7)
