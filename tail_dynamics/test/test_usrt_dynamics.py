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


def hole_path(model, q, k):
    """Tail-frame points where cable k crosses disks 0..3 (k < 3) or 0..6, from link_kinematics."""
    kin = link_kinematics(model, q)
    hole = model.holes[k % 3]
    centers = [kin.p_jnt[0] - model.L_DJ * kin.R[0][:, 2]]
    centers += [kin.p_jnt[i - 1] + model.L_JD * kin.R[i][:, 2] for i in range(1, 4 if k < 3 else 7)]
    return np.array([c + kin.R[i] @ hole for i, c in enumerate(centers)])


def capstan_load(model, q, qd, k, tension):
    """Generalized force of cable k by hand: capstan law along the routed polyline.

    Segment i (disk i-1 to disk i, across joint i) carries T_i = T_k exp(sum over the
    disks 1..i-1 of mu * psi * sign(v)), psi the polyline's turn at the disk, v the
    speed of the cable through it (rate of the length beyond it, + paying out); the
    load is -sum_i T_i d l_i / dq (virtual work of piecewise-constant tension).
    """
    def lengths(x):
        return np.linalg.norm(np.diff(hole_path(model, x, k), axis=0), axis=1)
    pts = hole_path(model, q, k)
    u = np.diff(pts, axis=0)
    u /= np.linalg.norm(u, axis=1)[:, None]
    psi = np.arccos(np.clip(np.sum(u[:-1] * u[1:], axis=1), -1, 1))        # disks 1..N-1
    dl = np.array([(lengths(q + 1e-6 * e) - lengths(q - 1e-6 * e)) / 2e-6 for e in np.eye(12)])  # (12, N)
    speed = np.cumsum((qd @ dl)[::-1])[::-1][1:]                             # through disks 1..N-1
    assert np.all(np.abs(speed) > 10 * model.friction_velocity)              # fully developed sliding
    seg = tension * np.exp(np.r_[0.0, np.cumsum(model.mu_friction * psi * np.sign(speed))])
    return -dl @ seg, speed


@pytest.mark.parametrize("pattern", ["reeled_in", "paid_out", "mixed"])
def test_belt_friction_matches_capstan_hand_calculation(pattern):
    """T u with friction = the capstan law along the cable path, for each sliding pattern."""
    fr = dataclasses.replace(MODEL, mu_friction=0.3)
    q = np.radians(np.r_[8, 12, 10, -6, 14, 9, 5, -4, 7, 11, 3, 6])
    T0 = transmission_matrix(MODEL, q)
    k = 3                                      # a segment-2 cable: five holes to slide through
    scale = 3.0 / np.linalg.norm(T0[:, k])     # cable speeds 0.04-0.2 m/s, >> friction_velocity
    if pattern == "reeled_in":
        qd = scale * T0[:, k]                  # every segment shortens
    elif pattern == "paid_out":
        qd = -scale * T0[:, k]
    else:                                      # segment 1 shortens, segment 2 lengthens
        qd = scale * T0[:, k] * np.r_[4, 4, 4, -1, -1, -1, 4, 4, 4, -1, -1, -1]
    expected, speed = capstan_load(fr, q, qd, k, 20.0)
    if pattern == "mixed":                     # the direction differs between holes of one cable
        assert speed.min() < 0 < speed.max()
    got = transmission_matrix(fr, q, qd)[:, k] * 20.0
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-7 * np.abs(expected).max())
    # the friction is a few per cent of the load, so the check above resolves it
    assert np.abs(got - T0[:, k] * 20.0).max() > 1e3 * 1e-7 * np.abs(expected).max()


def test_belt_friction_is_continuous_and_vanishes_at_rest():
    """Unit saturation sat(v / v_sat) (Eq. 4.45): no friction at rest, half the exponent at v_sat / 2."""
    fr = dataclasses.replace(MODEL, mu_friction=0.3)
    q = np.radians(np.r_[np.full(6, 10.0), np.full(6, 5.0)])
    T0 = transmission_matrix(MODEL, q)
    np.testing.assert_array_equal(transmission_matrix(fr, q), T0)
    fast = 1.0 / np.linalg.norm(T0[:, 0])       # reels cable 1 in at ~1 m/s ... at each hole
    v_hole2 = -np.sum(T0[2, 0] ** 2 + T0[8, 0] ** 2)   # speed through the disk before joint 3 per unit qd
    slow = 0.5 * fr.friction_velocity / abs(v_hole2)  # qd along joint 3 only: v = v_sat / 2 there
    qd = np.zeros(12)
    qd[[2, 8]] = slow * T0[[2, 8], 0]
    ratio = transmission_matrix(fr, q, qd)[2, 0] / T0[2, 0]
    ratio_fast = transmission_matrix(fr, q, np.r_[np.zeros(2), fast * T0[2, 0], np.zeros(5),
                                                  fast * T0[8, 0], np.zeros(3)])[2, 0] / T0[2, 0]
    # joint 3's tension passes the disks before joints 2 and 3; only the latter sees sliding here
    assert np.log(ratio) == pytest.approx(0.5 * np.log(ratio_fast), rel=1e-9)
    assert ratio_fast < 1.0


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
