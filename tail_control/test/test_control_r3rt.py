"""R3RT inner loop (section 7.3.1): Eq. 7.34 tracks a quintic bend-and-roll with the error of Eq. 7.35."""
from dataclasses import replace

import numpy as np
import pytest
import tail_dynamics.r3rt as r3rt
from scipy.linalg import expm

from tail_control.closed_loop import R3rtPlant, r3rt_sensing, run_closed_loop, true_state
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.control.common import (STATUS_ESTIMATE_INVALID, STATUS_OK, ControlOutput, Reference)
from tail_control.control.r3rt import R3rtController, gravity_hold
from tail_control.estimation.estimate import EstimateFlag, StateEstimate
from tail_control.references import r3rt_bend_and_roll

MODEL = r3rt.load_r3rt()
CONTROL, _ = load_control_parameters()
SENSORS, _ = load_sensor_parameters()
K0, K1 = np.array(CONTROL.K0), np.array(CONTROL.K1)
Q_FINAL = np.radians([90.0, 15.0, 15.0])   # roll 90 deg while both segments bend 15 deg per joint (90 deg each)
E0 = np.radians([5.0, -2.0, 3.0])          # initial error q - q_des at t = 0
reference = r3rt_bend_and_roll(Q_FINAL, 0.1, 0.6)   # quintic 0 -> Q_FINAL over [0.1, 0.6] s


def eq_7_35(t, e0):
    """Solution of e_dd + K1 e_d + K0 e = 0 from (e0, 0), per coordinate."""
    out = np.empty((len(t), 3))
    for i in range(3):
        A = np.array([[0.0, 1.0], [-K0[i], -K1[i]]])
        out[:, i] = [(expm(A * tk) @ [e0[i], 0.0])[0] for tk in t]
    return out


def _run(plant_model, sense, t_end=0.9):
    plant = R3rtPlant(plant_model, E0)
    return run_closed_loop(plant, R3rtController(MODEL, CONTROL), reference, sense, t_end, CONTROL.control_period)


def test_error_obeys_eq_7_35_with_matching_model():
    log = _run(MODEL, true_state(3))
    assert np.all(log.status == STATUS_OK)
    e = log.q - log.ref
    # Zero-order hold over dt delays the feedback by ~dt/2: relative deviation ~ omega_n dt (= 0.02).
    dev = np.abs(e - eq_7_35(log.t, E0)).max(axis=0)
    assert np.all(dev < 0.02 * np.abs(E0) + np.radians(0.01)), np.degrees(dev)
    assert np.abs(e[-1]).max() < np.radians(1e-3)


def test_robust_to_ten_percent_mass_error_in_the_plant():
    heavy = replace(MODEL, m_0=1.1 * MODEL.m_0, m_link=1.1 * MODEL.m_link, I_0=1.1 * MODEL.I_0,
                    I_link=1.1 * MODEL.I_link)
    log = _run(heavy, true_state(3), t_end=1.5)
    e = np.abs(log.q - log.ref)
    # The mismatch acts as a disturbance ~ 0.1 (M qdd + C qd + g): bounded error, converging after the motion
    # to the static offset 0.1 g / (K0 diag(M)) -- well under a degree.
    assert e.max() < np.abs(E0).max() + np.radians(1.0)
    assert e[log.t > 1.2].max() < np.radians(0.5)


def test_estimator_in_the_loop_tracks_within_quantization():
    log = _run(MODEL, r3rt_sensing(SENSORS, np.random.default_rng(11)))
    assert np.all(log.status == STATUS_OK)
    e = log.q - log.ref
    dev = np.abs(e - eq_7_35(log.t, E0)).max(axis=0)
    # + a few encoder counts (pulley count / 6 per joint) and the speed noise through the gains
    count = 2 * np.pi / 1024
    assert np.all(dev < 0.02 * np.abs(E0) + 3 * count * np.array([1, 1 / 6, 1 / 6]) + np.radians(0.02)), np.degrees(dev)


def test_invalid_estimate_gives_gravity_hold():
    q = np.radians([30.0, 10.0, -5.0])
    bad = StateEstimate(0.0, q, np.zeros(3), np.array([True, False, True]), np.ones(3, bool),
                        EstimateFlag.OUT_OF_RANGE)
    out = R3rtController(MODEL, CONTROL).step(bad, reference(0.0))
    assert isinstance(out, ControlOutput) and out.status == STATUS_ESTIMATE_INVALID
    # the hold balances gravity: zero acceleration at rest
    np.testing.assert_allclose(out.u, gravity_hold(MODEL, q))
    np.testing.assert_allclose(r3rt.forward_dynamics(MODEL, q, np.zeros(3), out.u), 0.0, atol=1e-9)
    nan = StateEstimate(0.0, np.full(3, np.nan), np.zeros(3), np.zeros(3, bool), np.zeros(3, bool), EstimateFlag.NAN)
    out = R3rtController(MODEL, CONTROL).step(nan, reference(0.0))
    assert out.status == STATUS_ESTIMATE_INVALID and np.all(np.isfinite(out.u))


def test_feedforward_equals_inverse_dynamics_at_zero_error():
    """Eq. 7.34 with q = q_des: u = T^-1 (M q_dd_des + C q_d + g), the model's inverse dynamics (which returns u)."""
    q, qd, qdd = np.radians([20.0, 5.0, -8.0]), np.array([1.0, -0.5, 2.0]), np.array([3.0, 10.0, -7.0])
    out = R3rtController(MODEL, CONTROL).step(
        StateEstimate(0.0, q, qd, np.ones(3, bool), np.ones(3, bool), EstimateFlag.NONE), Reference(q, qd, qdd))
    np.testing.assert_allclose(out.u, r3rt.inverse_dynamics(MODEL, q, qd, qdd), rtol=1e-10, atol=1e-10)
    assert out.tracking_error == pytest.approx(np.zeros(3))


def test_loop_survives_repeated_and_corrupt_frames():
    """Every 40th frame repeats the previous sequence number, every 55th has a NaN voltage: those steps
    send the safe command with STATUS_ESTIMATE_INVALID, the others track; nothing raises."""
    from tail_control.closed_loop import Sensing
    from tail_control.estimation.frames import R3rtEncoderFrame
    from tail_control.estimation.r3rt import R3rtEstimator
    from tail_control.estimation.r3rt import sensor_frame as frame_of

    def measure(t, k, q, qd):
        f = frame_of(SENSORS, q, qd, t, k - 1 if k % 40 == 39 else k)
        if k % 55 == 54:
            f = R3rtEncoderFrame(f.stamp, f.sequence, f.encoder_counts, np.array([np.nan, 0.0, 0.0]))
        return f

    log = _run(MODEL, Sensing(measure, R3rtEstimator(SENSORS).update))
    bad = (np.arange(len(log.t)) % 40 == 39) | (np.arange(len(log.t)) % 55 == 54)
    assert np.all(log.status[bad] == STATUS_ESTIMATE_INVALID) and np.all(log.status[~bad] == STATUS_OK)
    assert np.abs(log.q[-1] - log.ref[-1]).max() < np.radians(0.05)


def test_fallback_repeats_last_ok_command_then_holds_gravity():
    c = R3rtController(MODEL, CONTROL)
    q = np.radians([30.0, 10.0, -5.0])
    good = StateEstimate(0.0, q, np.zeros(3), np.ones(3, bool), np.ones(3, bool), EstimateFlag.NONE)
    ok = c.step(good, Reference(q + 0.1, np.zeros(3), np.zeros(3)))
    bad = StateEstimate(0.0, q, np.zeros(3), np.ones(3, bool), np.ones(3, bool), EstimateFlag.STALE)
    n_hold = int(CONTROL.command_hold / CONTROL.control_period + 1e-9)
    outs = [c.step(bad, reference(0.0)) for _ in range(n_hold + 2)]
    assert all(o.status == STATUS_ESTIMATE_INVALID for o in outs)
    for o in outs[:n_hold]:
        np.testing.assert_array_equal(o.u, ok.u)
    for o in outs[n_hold:]:
        np.testing.assert_allclose(o.u, gravity_hold(MODEL, q))
