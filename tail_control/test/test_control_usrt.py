"""USRT inner loop (section 7.3.2): Eqs. 7.36-7.45 in simulation against the USRT model."""
from dataclasses import replace

import numpy as np
import pytest
import tail_dynamics.usrt as usrt
from scipy.linalg import expm

from tail_control.closed_loop import UsrtPlant, run_closed_loop, true_state, usrt_rest_error, usrt_sensing
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.control.cable_sets import CABLE_SETS, choose_cable_set, null_direction
from tail_control.control.common import (NO_CABLE_SET, STATUS_ESTIMATE_INVALID, STATUS_FALLBACK_INFEASIBLE,
                                         STATUS_FALLBACK_SINGULAR, STATUS_OK, Reference)
from tail_control.control.usrt import MU, UsrtController, outer_loop_acceleration
from tail_control.estimation.estimate import EstimateFlag, StateEstimate
from tail_control.estimation.usrt_sensors import sensor_geometry
from tail_control.references import hold, usrt_rolling, usrt_yaw_bending

MODEL = usrt.load_usrt()
_, CONTROL = load_control_parameters()
_, SENSORS = load_sensor_parameters()
K0, K1 = np.array(CONTROL.K0), np.array(CONTROL.K1)
DT = CONTROL.control_period
T_MIN = MODEL.T_min
OK12 = np.ones(12, dtype=bool)


def _estimate(q, qd):
    return StateEstimate(0.0, np.asarray(q, float), np.asarray(qd, float), OK12, OK12, EstimateFlag.NONE)


def _settled(plant_model, z0, controller):
    """Plant brought to rest at z0 by the controller (1 s hold from the extended pose)."""
    plant = UsrtPlant(plant_model, np.zeros(12))
    run_closed_loop(plant, controller, hold(z0), true_state(12), 1.0, DT)
    return plant


def _z(log):
    return log.q @ MU.T


def test_control_law_identities_at_random_states():
    """Eq. 7.43 holds exactly: mu M (q_dd - a_OL) = 0; mu T u_ten = 0 (Eq. 7.39); min tension per segment = T_min."""
    rng = np.random.default_rng(21)
    for _ in range(20):
        q = rng.uniform(-0.25, 0.25, 12)
        qd = rng.uniform(-1, 1, 12)
        ref = Reference(MU @ q + rng.normal(0, 0.05, 4), rng.normal(0, 0.5, 4), rng.normal(0, 5, 4))
        c = UsrtController(MODEL, CONTROL)
        out = c.step(_estimate(q, qd), ref)
        assert out.status == STATUS_OK
        t = usrt.dynamics_terms(MODEL, q, qd)
        # co-routed cables k and k+3 act alike on segment 1 (the premise of Eq. 7.41)
        np.testing.assert_allclose((MU @ t.T)[[0, 2], :3], (MU @ t.T)[[0, 2], 3:], rtol=1e-12, atol=1e-15)
        a_ol = outer_loop_acceleration(K0, K1, MU @ q, MU @ qd, ref)
        qdd = usrt.forward_dynamics(MODEL, q, qd, out.u)
        scale = np.abs(MU @ t.M @ a_ol).max() + 1e-3
        np.testing.assert_allclose(MU @ t.M @ (qdd - a_ol), 0.0, atol=1e-9 * scale)
        assert out.u[:3].min() == pytest.approx(T_MIN, abs=1e-9)
        assert out.u[3:].min() == pytest.approx(T_MIN, abs=1e-9)
        # u_act lives on the reported set: the two other cables carry only u_ten, which mu T annihilates
        a, b, cc, d = CABLE_SETS[out.active_cable_set]
        u_act = np.zeros(6)
        sub = MU @ t.T[:, [a, b, cc, d]]
        u_act[[a, b, cc, d]] = np.linalg.solve(sub, MU @ (t.M @ a_ol + t.Cqd + t.d + t.k + t.g))
        assert u_act.min() >= -1e-9
        np.testing.assert_allclose(MU @ t.T @ (out.u - u_act), 0.0, atol=1e-9 * np.abs(MU @ t.T).max() * out.u.max())


def test_step_response_follows_eq_7_46():
    c = UsrtController(MODEL, CONTROL)
    plant = _settled(MODEL, np.zeros(4), c)
    z_step = np.radians([10.0, 5.0, -10.0, 8.0])
    log = run_closed_loop(plant, c, hold(z_step), true_state(12), 0.6, DT)
    assert np.all(log.status == STATUS_OK) and log.u.min() >= T_MIN - 1e-9
    e = _z(log) - log.ref
    e0, ed0 = e[0], MU @ log.qd[0]
    pred = np.array([[(expm(np.array([[0, 1.0], [-K0[i], -K1[i]]]) * t) @ [e0[i], ed0[i]])[0] for i in range(4)]
                     for t in log.t])
    dev = np.abs(e - pred).max(axis=0)
    # Eq. 7.43 fixes mu M (q_dd - a_OL) = 0, not mu (q_dd - a_OL) = 0 as Eq. 7.44 takes: the joints of a
    # segment do not share a_OL equally, and z_dd departs from Eq. 7.46 by the inertia-weighted spread.
    # Measured: <= 9 % of the step (doc/control.md); zero-order hold adds ~ omega_n dt = 1.5 %.
    assert np.all(dev < 0.12 * np.abs(z_step).max()), np.degrees(dev)
    assert np.abs(e[-1]).max() < 0.05 * np.abs(z_step).max()


@pytest.mark.parametrize("case", ["yaw", "roll"])
def test_section_6_2_5_trajectories_track_with_tensions_above_t_min(case):
    if case == "yaw":   # Eq. 6.93: 15 deg per joint (90 deg tail bend) in 0.5 s
        ref, t_end, stroke = usrt_yaw_bending(np.radians(15.0), 0.0, 0.5), 0.8, np.radians(45.0)
    else:               # Eq. 6.97: roll -180 deg at beta_des = 15 deg in 0.8 s
        ref, t_end, stroke = usrt_rolling(np.radians(15.0), 0.0, -np.pi, 0.0, 0.8), 1.1, np.radians(45.0)
    c = UsrtController(MODEL, CONTROL)
    plant = _settled(MODEL, ref(0.0).position, c)
    log = run_closed_loop(plant, c, ref, true_state(12), t_end, DT)
    assert np.all(log.status == STATUS_OK)
    assert log.u.min() >= T_MIN - 1e-9 and log.u.max() <= CONTROL.T_max
    e = np.abs(_z(log) - log.ref)
    assert e.max() < 0.1 * stroke
    assert e[-1].max() < 0.02 * stroke


FRICTION = 0.05   # belt friction of the perturbed plant (control study's USRT_FRICTION)


@pytest.mark.parametrize("mu", [0.0, FRICTION])
@pytest.mark.parametrize("case", ["yaw", "roll"])
def test_robust_to_mass_error_and_cable_friction_in_the_plant(case, mu):
    """Plant 10 % heavier, with and without belt friction: tracking converges to the derived rest state.

    The rest state is the quasi-static balance of :func:`usrt_rest_error` (Eq. 7.45 against the
    plant's k + g = T_p u); the simulation is the full dynamic plant.
    """
    plant_model = replace(MODEL, m_0=1.1 * MODEL.m_0, m_link=1.1 * MODEL.m_link, I_link=1.1 * MODEL.I_link,
                          mu_friction=mu)
    if case == "yaw":
        ref, t_motion = usrt_yaw_bending(np.radians(15.0), 0.0, 0.5), 0.5
    else:
        ref, t_motion = usrt_rolling(np.radians(15.0), 0.0, -np.pi, 0.0, 0.8), 0.8
    c = UsrtController(MODEL, CONTROL)
    plant = _settled(plant_model, ref(0.0).position, c)
    log = run_closed_loop(plant, c, ref, true_state(12), 3.0 if mu > 0 else 2.0, DT)
    assert np.all(log.status == STATUS_OK) and log.u.min() >= T_MIN - 1e-9
    z_err = _z(log) - log.ref
    e = np.abs(z_err)
    z_mass, band = usrt_rest_error(MODEL, plant_model, K0, log.q[-1], log.u[-1])
    # converging: after the motion the error only shrinks (each coordinate, 0.5 s windows)
    after = e[log.t >= t_motion]
    windows = after[: len(after) // 500 * 500].reshape(-1, 500, 4).max(axis=1)
    assert np.all(np.diff(windows, axis=0) <= 0.02 * windows[0] + 1e-4), np.degrees(windows)
    if mu == 0.0:
        # frictionless: the PD settles on the mass offset (measured 1.9/2.2 deg pitch, 0 yaw for the
        # yaw bend; 1.6/4.1 deg for the roll) -- agreement limited by the residual motion (e^-15t)
        assert np.all(band == 0.0)
        np.testing.assert_allclose(z_err[-1], z_mass, rtol=0, atol=np.radians(0.05))
    else:
        # ... into the rest band of the quasi-static balance (mass offset +- fully developed friction;
        # measured at 3 s: yaw eta_2 -8.0 deg inside +-24.9, roll psi_2 19.3 deg inside 4.0 +- 28.2)
        assert np.all(np.abs(z_err[-1] - z_mass) <= band), (np.degrees(z_err[-1]), np.degrees(z_mass),
                                                            np.degrees(band))


def test_estimator_in_the_loop_matches_true_state_run():
    geometry = sensor_geometry(SENSORS, MODEL.beta_lim)
    ref = usrt_yaw_bending(np.radians(15.0), 0.0, 0.5)
    runs = []
    for sense in (true_state(12), usrt_sensing(MODEL, geometry, SENSORS, np.random.default_rng(5))):
        c = UsrtController(MODEL, CONTROL)
        plant = _settled(MODEL, ref(0.0).position, c)
        runs.append(run_closed_loop(plant, c, ref, sense, 0.8, DT))
    assert np.all(runs[1].status == STATUS_OK) and runs[1].u.min() >= T_MIN - 1e-9
    # distance noise 0.02 mm -> ~0.05 deg per joint angle; gyro noise through K1: a fraction of a degree in z
    diff = np.abs(_z(runs[0]) - _z(runs[1])).max()
    assert diff < np.radians(0.5)


def test_fallbacks_return_safe_commands_with_status():
    c = UsrtController(MODEL, CONTROL)
    ref = hold(np.zeros(4))(0.0)
    bad = StateEstimate(0.0, np.zeros(12), np.zeros(12), OK12, OK12, EstimateFlag.STALE)
    out = c.step(bad, ref)
    assert out.status == STATUS_ESTIMATE_INVALID and out.active_cable_set == NO_CABLE_SET
    np.testing.assert_array_equal(out.u, T_MIN)
    # a state the model rejects (beyond its physical range) -> singular fallback, no exception
    out = c.step(_estimate(np.full(12, 1.2), np.zeros(12)), ref)
    assert out.status == STATUS_FALLBACK_SINGULAR and np.all(out.u == T_MIN)
    # a demand beyond the cable rating -> infeasible fallback
    huge = Reference(np.zeros(4), np.zeros(4), np.full(4, 1e6))
    out = c.step(_estimate(np.zeros(12), np.zeros(12)), huge)
    assert out.status == STATUS_FALLBACK_INFEASIBLE and np.all(out.u == T_MIN)


def test_cable_set_choice_and_null_direction_rules():
    u = np.zeros((9, 6))
    u[:] = -1.0
    regular = np.ones(9, dtype=bool)
    assert choose_cable_set(u, regular, -1, 1e-9, 0.05) == -1
    u[4] = [1, 0, 2, 3, 0, 1]
    u[7] = [0, 1, 1, 3, 0, 1]   # qualifies, smaller total
    assert choose_cable_set(u, regular, -1, 1e-9, 0.05) == 7
    assert choose_cable_set(u, regular, 4, 1e-9, 0.05) == 4   # keep the active set while it qualifies
    u[4, 1] = -0.04             # inside the hysteresis band: kept ...
    assert choose_cable_set(u, regular, 4, 1e-9, 0.05) == 4
    u[4, 1] = -0.06             # ... beyond it: switch
    assert choose_cable_set(u, regular, 4, 1e-9, 0.05) == 7
    regular[7] = False
    u[4, 1] = 0.0
    assert choose_cable_set(u, regular, -1, 1e-9, 0.05) == 4
    ok, n = null_direction(np.array([1.0, -0.5, -0.5]), np.array([0.0, 0.8, -0.8]))
    assert ok and np.allclose(n, np.ones(3) / np.sqrt(3))
    ok, _ = null_direction(np.array([1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))  # null vector (1,-1,0)
    assert not ok



def test_loop_survives_bad_sensor_frames():
    """NaN and impossible distances every 30th / 45th frame: flagged, safe command for that step, no raise."""
    from tail_control.closed_loop import Sensing
    from tail_control.estimation.frames import UsrtSensorFrame
    from tail_control.estimation.usrt import UsrtEstimator
    from tail_control.estimation.usrt_sensors import sensor_frame as frame_of

    geometry = sensor_geometry(SENSORS, MODEL.beta_lim)

    def measure(t, k, q, qd):
        f = frame_of(MODEL, geometry, SENSORS, q, qd, t, k)
        d = f.distances.copy()
        if k % 30 == 29:
            d[3] = np.nan
        if k % 45 == 44:
            d[8] = 1.0  # a 1 m sensor reading
        return UsrtSensorFrame(f.stamp, f.sequence, d, f.gyros)

    ref = usrt_yaw_bending(np.radians(15.0), 0.0, 0.5)
    c = UsrtController(MODEL, CONTROL)
    plant = _settled(MODEL, ref(0.0).position, c)
    log = run_closed_loop(plant, c, ref, Sensing(measure, UsrtEstimator(geometry, SENSORS.stale_timeout).update),
                          0.7, DT)
    k = np.arange(len(log.t))
    bad = (k % 30 == 29) | (k % 45 == 44)
    assert np.all(log.status[bad] == STATUS_ESTIMATE_INVALID) and np.all(log.status[~bad] == STATUS_OK)
    assert log.u.min() >= T_MIN - 1e-9
    assert np.abs(_z(log)[-1] - log.ref[-1]).max() < np.radians(1.0)


def test_fallback_repeats_last_ok_command_then_relaxes():
    c = UsrtController(MODEL, CONTROL)
    q = np.radians(np.r_[np.full(6, 5.0), np.full(6, -4.0)])
    ok = c.step(_estimate(q, np.zeros(12)), hold(MU @ q + 0.05)(0.0))
    assert ok.status == STATUS_OK
    bad = StateEstimate(0.0, q, np.zeros(12), OK12, OK12, EstimateFlag.NAN)
    n_hold = int(CONTROL.command_hold / CONTROL.control_period + 1e-9)
    outs = [c.step(bad, hold(MU @ q)(0.0)) for _ in range(n_hold + 2)]
    assert all(o.status == STATUS_ESTIMATE_INVALID and o.active_cable_set == NO_CABLE_SET for o in outs)
    for o in outs[:n_hold]:
        np.testing.assert_array_equal(o.u, ok.u)
    for o in outs[n_hold:]:
        np.testing.assert_array_equal(o.u, T_MIN)
