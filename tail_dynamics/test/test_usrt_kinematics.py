"""USRT kinematics (Eqs. 6.42-6.60, 6.95-6.96): frames, cable displacements, bending-plane maps."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tail_dynamics.usrt import (bending_plane_to_pitch_yaw, cable_displacements, link_kinematics,
                                load_usrt, net_angles_to_segment_bend, pitch_yaw_to_bending_plane,
                                reduced_state_matrix, segment_bend_to_net_angles,
                                transmission_matrix)

MODEL = load_usrt()
RNG = np.random.default_rng(7)
Z = np.array([0.0, 0.0, 1.0])


def test_extended_tail_is_straight_along_z():
    kin = link_kinematics(MODEL, np.zeros(12))
    np.testing.assert_allclose(np.diff(kin.p_jnt, axis=0), np.tile([0, 0, MODEL.L_JJ], (5, 1)), atol=1e-15)
    np.testing.assert_allclose(cable_displacements(MODEL, np.zeros(12)), 0.0, atol=1e-15)


def test_cable_displacement_of_a_pitched_joint_by_the_law_of_cosines():
    """One joint pitched by phi: the hole-to-hole distance in the x-z plane (Eq. 6.57)."""
    phi = np.radians(20)
    q = np.zeros(12)
    q[0] = phi
    # bottom hole (180 deg) at x = -r: points at (-r, -L_DJ) and R_Y(phi)(-r, L_JD) about the joint
    r, a, b = MODEL.r_hl, MODEL.L_DJ, MODEL.L_JD
    la, lb = np.hypot(r, a), np.hypot(r, b)
    angle = np.pi - np.arctan2(r, a) - np.arctan2(r, b) + phi
    expected = np.sqrt(la**2 + lb**2 - 2 * la * lb * np.cos(angle)) - MODEL.L_JJ
    delta = cable_displacements(MODEL, q)
    assert delta[1] == pytest.approx(expected, rel=1e-12)   # cable 2 uses hole 2 at 180 deg
    assert delta[4] == pytest.approx(expected, rel=1e-12)   # co-routed cable 5
    assert delta[1] > 0 > delta[0]                          # tip up: bottom path longer, top shorter
    assert transmission_matrix(MODEL, q)[0, 1] < 0          # so pulling cable 2 pitches down


def test_reduced_state_matrix_sums_segment_angles():
    q = np.arange(12.0)
    np.testing.assert_array_equal(reduced_state_matrix() @ q, [0 + 1 + 2, 3 + 4 + 5, 6 + 7 + 8, 9 + 10 + 11])


def test_bending_plane_map_solves_eq_6_96():
    kappa = RNG.uniform(-np.pi, np.pi, 50)
    beta = RNG.uniform(0.01, MODEL.beta_lim, 50)
    phi, theta = bending_plane_to_pitch_yaw(kappa, beta)
    lhs = Rotation.from_euler("ZY", np.c_[kappa, beta]).apply(Z)     # R_Z(kappa) R_Y(beta) z
    rhs = Rotation.from_euler("YX", np.c_[phi, theta]).apply(Z)      # R_Y(phi) R_X(theta) z
    np.testing.assert_allclose(lhs, rhs, atol=1e-14)
    assert np.all(np.abs(phi) <= MODEL.beta_lim + 1e-12) and np.all(np.abs(theta) <= MODEL.beta_lim + 1e-12)
    k2, b2 = pitch_yaw_to_bending_plane(phi, theta)
    np.testing.assert_allclose(b2, beta, atol=1e-13)
    np.testing.assert_allclose(np.angle(np.exp(1j * (k2 - kappa))), 0.0, atol=1e-12)


def test_roll_initial_conditions_of_eqs_6_97_to_6_99():
    b = np.radians(15)
    phi, theta = bending_plane_to_pitch_yaw(np.radians([0, 90, 180]), b)
    np.testing.assert_allclose(np.degrees(phi), [15, 0, -15], atol=1e-12)    # +pitch, 0, -pitch
    np.testing.assert_allclose(np.degrees(theta), [0, -15, 0], atol=1e-12)   # 0, -yaw, 0


def test_segment_map_eq_6_60_and_its_domain():
    psi, eta = segment_bend_to_net_angles(MODEL, np.radians(30), np.radians(60))
    xi, chi = net_angles_to_segment_bend(MODEL, psi, eta)
    assert np.degrees([xi, chi]) == pytest.approx([30, 60])
    lhs = Rotation.from_euler("ZY", [np.radians(30), np.radians(20)]).apply(Z)
    rhs = Rotation.from_euler("YX", [psi / 3, eta / 3]).apply(Z)
    np.testing.assert_allclose(lhs, rhs, atol=1e-14)
    with pytest.raises(ValueError, match="chi must lie in"):
        segment_bend_to_net_angles(MODEL, 0.0, np.radians(106))
    with pytest.raises(ValueError, match="eta must lie in"):
        net_angles_to_segment_bend(MODEL, 0.0, np.radians(-110))
