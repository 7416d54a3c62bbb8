"""The legged plant's tail sources on the models' fast paths step exactly like the checked models."""
import numpy as np
from legged_sim.tail_coupling import R3rtTail, UsrtTail
from tail_control.config import load_control_parameters
from tail_control.control.common import Reference
from tail_control.control.r3rt import R3rtController
from tail_control.control.usrt import UsrtController

from tail_dynamics import r3rt, usrt

USRT, R3RT = usrt.load_usrt(), r3rt.load_r3rt()
R3_PARAMS, U_PARAMS = load_control_parameters()


def _maneuver(t):
    return Reference(np.array([0.0, 0.2, -0.1]) * min(t / 0.05, 1.0), np.zeros(3), np.zeros(3))


def test_legged_tail_sources_step_like_the_checked_models():
    tail = R3rtTail(R3RT, R3rtController(R3RT, R3_PARAMS), _maneuver, np.zeros(3))
    q, qd = tail.q.copy(), tail.qd.copy()
    F, M = tail.step(0.0, 1e-3)
    qdd, F_ref, M_ref = r3rt.forward_dynamics_and_base_wrench(R3RT, q, qd, tail.u)
    np.testing.assert_array_equal(F, F_ref)
    np.testing.assert_array_equal(M, M_ref)
    np.testing.assert_array_equal(tail.qd, qd + 1e-3 * qdd)
    z = np.zeros(4)
    utail = UsrtTail(USRT, UsrtController(USRT, U_PARAMS), lambda t: Reference(z + 0.02, z, z), np.zeros(12))
    q, qd = utail.q.copy(), utail.qd.copy()
    F, M = utail.step(0.0, 1e-3)
    out = usrt.plant_step(USRT, q, qd, 1e-3, tensions=utail.u)
    np.testing.assert_array_equal(utail.q, out.q)
    w = usrt.base_wrench(USRT, q, qd, (out.qd - qd) / 1e-3)
    np.testing.assert_allclose(np.r_[F, M], np.r_[usrt.R_LC_T.T @ w[:3], usrt.R_LC_T.T @ w[3:]], rtol=1e-15,
                               atol=1e-15)


def _run_tail(tail, steps: int, dt: float = 1e-3):
    """(true q, the estimates the controller acted on) over ``steps`` plant steps (control every 2 ms)."""
    q, est = [], []
    for k in range(steps):
        tail.step(k * dt, dt)
        if k % 2 == 0 and tail.estimate is not None:
            est.append(tail.estimate)
        q.append(tail.q.copy())
    return np.array(q), est


def test_the_sensing_path_hands_the_controller_the_sensors_estimate():
    """R3rtTail with ``sensing``: ideal sensors (closed_loop.true_state) step bit for bit like the true-state
    tail; through the R3RT sensor model without noise (sensors.yaml: 10-bit encoders, roll 1:1 belt,
    pulley = 6 beta) each estimate lies within half a count of the true angle (the estimator takes the
    bin's centre: roll pi/1024, beta pi/(6 1024)) and its rates are the true rates (ESCON voltages
    inverted exactly), and it is stamped with its step's time; the quantized loop moves the tail
    off the true-state run."""
    from tail_control.closed_loop import r3rt_sensing, true_state
    from tail_control.config import load_sensor_parameters
    sensors = load_sensor_parameters()[0]
    def tail(sensing=None, integrator="euler"):
        return R3rtTail(R3RT, R3rtController(R3RT, R3_PARAMS), _maneuver, np.zeros(3), sensing=sensing,
                        integrator=integrator)
    plain, _ = _run_tail(tail(), 200)
    ideal, _ = _run_tail(tail(true_state(3)), 200)
    np.testing.assert_array_equal(ideal, plain)
    sensed_tail = tail(r3rt_sensing(sensors, None))
    states = []
    for k in range(200):
        q, qd = sensed_tail.q.copy(), sensed_tail.qd.copy()
        sensed_tail.step(k * 1e-3, 1e-3)
        states.append((q, qd, sensed_tail.estimate))
    half = np.pi / sensors.encoder_counts_per_rev * np.array([1 / sensors.roll_belt_ratio, 1 / 6, 1 / 6])
    for k, (q, qd, est) in enumerate(states):
        assert est.valid and est.stamp == k * 1e-3
        assert np.all(np.abs(est.q - q) <= half * (1 + 1e-9))
        np.testing.assert_allclose(est.qd, qd, rtol=1e-12, atol=1e-15)
    errors = np.array([np.abs(est.q - q) for q, _, est in states])
    assert np.all(errors.max(0) > 0.5 * half)          # the quantization shows: not the true state handed on
    assert np.abs(np.array([s[0] for s in states[1:]]) - plain[:-1]).max() > 1e-6


def test_the_rk4_tail_steps_like_the_tail_plant():
    """integrator="rk4": one step is r3rt.plant_step (the tail_plant node's R3rtPlant) under the held
    command, the returned wrench the forward dynamics' at the step's start (as with the Euler step)."""
    tail = R3rtTail(R3RT, R3rtController(R3RT, R3_PARAMS), _maneuver, np.zeros(3), integrator="rk4")
    tail.step(0.0, 1e-3)
    q, qd = tail.q.copy(), tail.qd.copy()
    F, M = tail.step(1e-3, 1e-3)
    q_next, qd_next = r3rt.plant_step(R3RT, q, qd, tail.u, 1e-3)
    np.testing.assert_array_equal(tail.q, q_next)        # the compiled RK4 is bit for bit the checked one
    np.testing.assert_array_equal(tail.qd, qd_next)
    _, F_ref, M_ref = r3rt.forward_dynamics_and_base_wrench(R3RT, q, qd, tail.u)
    np.testing.assert_array_equal(np.r_[F, M], np.r_[F_ref, M_ref])
