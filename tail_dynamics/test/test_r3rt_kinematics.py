"""R3RT link kinematics (Eqs. 6.5-6.11, 6.17-6.19) against Pinocchio and finite differences."""
import numpy as np
import pinocchio as pin
import pytest

from tail_dynamics.r3rt import gear_coupling, link_kinematics, load_r3rt
from tail_dynamics.r3rt.pinocchio_chain import build_pinocchio_chain

MODEL = load_r3rt()
G = gear_coupling()
RNG = np.random.default_rng(7)


def test_frames_and_coms_equal_pinocchio_placements():
    pm = build_pinocchio_chain(MODEL)
    pd = pm.createData()
    for q in RNG.uniform(-np.pi, np.pi, (10, 3)):
        kin = link_kinematics(MODEL, q)
        pin.forwardKinematics(pm, pd, G @ q)
        for i in range(13):
            oMi = pd.oMi[i + 1]
            np.testing.assert_allclose(kin.R[i], oMi.rotation, atol=1e-14)
            np.testing.assert_allclose(kin.p_jnt[i], oMi.translation, atol=1e-14)
            np.testing.assert_allclose(kin.p_com[i], oMi.act(pm.inertias[i + 1].lever), atol=1e-14)
            axis = np.array([0.0, 0.0, 1.0]) if i == 0 else np.array([0.0, 1.0, 0.0])
            np.testing.assert_allclose(kin.xi[i], oMi.rotation @ axis, atol=1e-14)


def test_jacobians_are_derivatives_of_positions_and_orientations():
    h = 1e-6
    for q in RNG.uniform(-np.pi, np.pi, (5, 3)):
        kin = link_kinematics(MODEL, q)
        for k, e in enumerate(np.eye(3)):
            plus, minus = link_kinematics(MODEL, q + h * e), link_kinematics(MODEL, q - h * e)
            dp = (plus.p_com - minus.p_com) / (2 * h)
            np.testing.assert_allclose(kin.J_p[:, :, k], dp, atol=1e-8)
            dR = (plus.R - minus.R) / (2 * h)
            W = dR @ np.transpose(kin.R, (0, 2, 1))       # skew(J_w column k)
            np.testing.assert_allclose(kin.J_w[:, :, k], np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], 1),
                                       atol=1e-8)


def test_jacobian_rates_are_time_derivatives():
    h = 1e-6
    for q, qd in zip(RNG.uniform(-np.pi, np.pi, (5, 3)), RNG.uniform(-3, 3, (5, 3))):
        kin = link_kinematics(MODEL, q, qd)
        plus, minus = link_kinematics(MODEL, q + h * qd), link_kinematics(MODEL, q - h * qd)
        np.testing.assert_allclose(kin.Jd_p, (plus.J_p - minus.J_p) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(kin.Jd_w, (plus.J_w - minus.J_w) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(kin.v_com, (plus.p_com - minus.p_com) / (2 * h), atol=1e-7)


def test_wrong_state_shape_names_the_argument():
    with pytest.raises(ValueError, match=r"q must have shape \(3,\)"):
        link_kinematics(MODEL, [0.0, 0.1])
    with pytest.raises(ValueError, match=r"qd must have shape \(3,\)"):
        link_kinematics(MODEL, np.zeros(3), np.zeros(13))
