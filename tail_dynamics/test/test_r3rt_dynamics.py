"""R3RT equations of motion (Eq. 6.4) against Pinocchio, energy and finite differences."""
import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from tail_dynamics.r3rt import (coriolis_vector, dynamics_terms, forward_dynamics, gear_coupling,
                                gravity_vector, inverse_dynamics, kinetic_energy, load_r3rt,
                                mass_matrix, potential_energy, transmission_matrix)
from tail_dynamics.r3rt.pinocchio_chain import build_pinocchio_chain

MODEL = load_r3rt()
G = gear_coupling()
RNG = np.random.default_rng(20261213)
# Perturbed variants: the reduction must hold for any masses/geometry, not just Table 6.1.
MODELS = {
    "table_6_1": MODEL,
    "perturbed": dataclasses.replace(MODEL, m_link=0.11, m_0=2.1, L_JC=0.021,
                                     I_link=np.array([3e-4, 1e-4, 2.5e-4]),
                                     p_0_JC=np.array([0.01, 0.0, 0.02]),
                                     p_01_jnt=np.array([0.004, 0.0, 0.12])),
}


def random_states(n):
    q = RNG.uniform([-np.pi, -0.5, -0.5], [np.pi, 0.5, 0.5], (n, 3))   # |joint angle| < 29 deg
    qd = RNG.uniform(-4.0, 4.0, (n, 3))
    return q, qd


def pinocchio_terms(model, q, qd):
    """G^T M13 G, G^T (rnea(q13, G qd, 0) - g13), G^T g13 on the 13-joint chain."""
    pm = build_pinocchio_chain(model)
    pd = pm.createData()
    q13, v13, zero = G @ q, G @ qd, np.zeros(13)
    M13 = pin.crba(pm, pd, q13).copy()
    M13 = np.triu(M13) + np.triu(M13, 1).T
    g13 = pin.rnea(pm, pd, q13, zero, zero).copy()
    b13 = pin.rnea(pm, pd, q13, v13, zero).copy()
    return G.T @ M13 @ G, G.T @ (b13 - g13), G.T @ g13


def rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_terms_equal_pinocchio_crba_rnea(name):
    model = MODELS[name]
    for q, qd in zip(*random_states(20)):
        M_ref, C_ref, g_ref = pinocchio_terms(model, q, qd)
        M, Cqd, g = dynamics_terms(model, q, qd)
        assert rel(M, M_ref) < 1e-9
        assert rel(Cqd, C_ref) < 1e-9
        assert rel(g, g_ref) < 1e-9


@pytest.mark.parametrize("name", sorted(MODELS))
def test_single_term_functions_equal_pinocchio(name):
    """mass_matrix, coriolis_vector, gravity_vector on their own (M and g evaluated at q_d = 0)."""
    model = MODELS[name]
    for q, qd in zip(*random_states(5)):
        M_ref, C_ref, g_ref = pinocchio_terms(model, q, qd)
        assert rel(mass_matrix(model, q), M_ref) < 1e-9
        assert rel(coriolis_vector(model, q, qd), C_ref) < 1e-9
        assert rel(gravity_vector(model, q), g_ref) < 1e-9


def test_mass_matrix_symmetric_positive_definite():
    for q in RNG.uniform(-np.pi, np.pi, (200, 3)):
        M = mass_matrix(MODEL, q)
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_mass_matrix_gives_link_kinetic_energy():
    # 1/2 qd^T M qd against the sum over links of 1/2 m v^2 + 1/2 w^T I w (link_kinematics).
    for q, qd in zip(*random_states(20)):
        T_links = kinetic_energy(MODEL, q, qd)
        assert 0.5 * qd @ mass_matrix(MODEL, q) @ qd == pytest.approx(T_links, rel=1e-12)


def test_gravity_is_gradient_of_potential_energy():
    h = 1e-6
    for q in RNG.uniform(-np.pi, np.pi, (10, 3)):
        fd = np.array([(potential_energy(MODEL, q + h * e) - potential_energy(MODEL, q - h * e)) / (2 * h)
                       for e in np.eye(3)])
        np.testing.assert_allclose(gravity_vector(MODEL, q), fd, rtol=1e-7, atol=1e-8)


def test_transmission_is_virtual_work_of_joint_moments():
    # Eq. 6.31 joint moments projected on the joint axes and summed per segment (Eq. 6.32).
    r = MODEL.r_cbl
    for tau, T1, T2 in RNG.uniform(-50.0, 50.0, (5, 3)):
        joint = np.concatenate([[tau], np.full(3, (T1 + T2) * r), np.full(3, (T1 - T2) * r),
                                np.full(6, T2 * r)])
        np.testing.assert_allclose(transmission_matrix(MODEL) @ [tau, T1, T2], G.T @ joint, rtol=1e-14)


def test_inverse_and_forward_dynamics_round_trip():
    for q, qd in zip(*random_states(20)):
        qdd = RNG.uniform(-50.0, 50.0, 3)
        u = inverse_dynamics(MODEL, q, qd, qdd)
        np.testing.assert_allclose(forward_dynamics(MODEL, q, qd, u), qdd, rtol=1e-10, atol=1e-9)
        u_back = inverse_dynamics(MODEL, q, qd, forward_dynamics(MODEL, q, qd, u))
        np.testing.assert_allclose(u_back, u, rtol=1e-10, atol=1e-9)


def test_free_motion_conserves_energy():
    # u = 0, no damping: the tail swings and rolls under gravity for 2 s.
    q0 = np.array([0.3, np.deg2rad(5.0), np.deg2rad(-8.0)])
    qd0 = np.array([2.0, 1.0, -1.5])

    def rhs(_, y):
        return np.concatenate([y[3:], forward_dynamics(MODEL, y[:3], y[3:], np.zeros(3))])

    sol = solve_ivp(rhs, (0.0, 2.0), np.concatenate([q0, qd0]), method="DOP853",
                    rtol=1e-11, atol=1e-12, dense_output=False, t_eval=np.linspace(0.0, 2.0, 41))
    assert sol.success
    kin = np.array([kinetic_energy(MODEL, y[:3], y[3:]) for y in sol.y.T])
    pot = np.array([potential_energy(MODEL, y[:3]) for y in sol.y.T])
    energy = kin + pot
    # Relative to the energy that is exchanged (the kinetic energy), not to an arbitrary datum.
    assert np.ptp(kin) > 0.1 * kin.max()            # the motion really exchanges energy
    assert np.max(np.abs(energy - energy[0])) / kin.max() < 1e-6
