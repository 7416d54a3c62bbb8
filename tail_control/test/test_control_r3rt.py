"""R3RT inner loop (section 7.3.1): Eq. 7.34 tracks a quintic bend-and-roll with the error of Eq. 7.35."""
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import expm
from tail_control.closed_loop import (
    R3rtPlant,
    r3rt_sensing,
    run_closed_loop,
    true_state,
)
from tail_control.config import load_control_parameters, load_sensor_parameters
from tail_control.control.common import (
    STATUS_ESTIMATE_INVALID,
    STATUS_FALLBACK_SINGULAR,
    STATUS_OK,
    ControlOutput,
    Reference,
)
from tail_control.control.r3rt import R3rtController, gravity_hold
from tail_control.estimation.estimate import EstimateFlag, StateEstimate
from tail_control.references import r3rt_bend_and_roll
from tail_dynamics.r3rt.params import JOINTS_PER_SEGMENT, gear_coupling
from tail_dynamics.r3rt.pinocchio_chain import build_pinocchio_chain

from tail_dynamics import r3rt

MODEL = r3rt.load_r3rt()
LOADED, _ = load_control_parameters()
# Eq. 7.35 is the PD's closed loop: these tests run the law without the integral term (tested below)
CONTROL = replace(LOADED, integral_action=False)
SENSORS, _ = load_sensor_parameters()
K0, K1 = np.array(CONTROL.K0), np.array(CONTROL.K1)
G = gear_coupling()
PIN = build_pinocchio_chain(MODEL)
PIN_DATA = PIN.createData()
# Eq. 6.32 written out: roll torque direct, each segment's cable pair on a pulley of radius r_cbl over six joints
T_HAND = np.diag([1.0, JOINTS_PER_SEGMENT * MODEL.r_cbl, JOINTS_PER_SEGMENT * MODEL.r_cbl])


def pinocchio_forward(q, qd, u, rotor=np.zeros(3)):
    """q_dd of the R3RT from Pinocchio's 13-joint chain (CRBA + RNEA, reduced by the gear map G of Eq. 6.5):
    an implementation that shares nothing with tail_dynamics.r3rt.dynamics_terms; ``rotor``: motor
    inertias [kg m^2] on the three state coordinates added to the reduced mass matrix."""
    q13, v13 = G @ q, G @ qd
    M13 = pin.crba(PIN, PIN_DATA, q13).copy()
    M13 = np.triu(M13) + np.triu(M13, 1).T
    b13 = pin.rnea(PIN, PIN_DATA, q13, v13, np.zeros(13)).copy()
    return np.linalg.solve(G.T @ M13 @ G + np.diag(rotor), T_HAND @ u - G.T @ b13)


class PinocchioPlant(R3rtPlant):
    """R3rtPlant (RK4) on Pinocchio's dynamics instead of the model the controller uses."""

    def step(self, u, dt):
        def f(q, qd):
            return pinocchio_forward(q, qd, u)
        q, qd = self.q, self.qd
        a1 = f(q, qd)
        a2 = f(q + 0.5 * dt * qd, qd + 0.5 * dt * a1)
        a3 = f(q + 0.5 * dt * (qd + 0.5 * dt * a1), qd + 0.5 * dt * a2)
        a4 = f(q + dt * (qd + 0.5 * dt * a2), qd + dt * a3)
        self.q = q + dt * qd + dt * dt / 6 * (a1 + a2 + a3)
        self.qd = qd + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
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


def _run(plant_model, sense, t_end=0.9, control=CONTROL, plant=None):
    plant = R3rtPlant(plant_model, E0) if plant is None else plant
    return run_closed_loop(plant, R3rtController(MODEL, control), reference, sense, t_end, control.control_period)


def test_command_gives_the_outer_loop_acceleration_in_pinocchio():
    """Eq. 7.34 linearizes exactly: the command u, applied to Pinocchio's chain, gives q_dd = v."""
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd = rng.uniform(-0.5, 0.5, 3), rng.uniform(-2, 2, 3)
        ref = Reference(q + rng.normal(0, 0.05, 3), qd + rng.normal(0, 0.5, 3), rng.normal(0, 5, 3))
        out = R3rtController(MODEL, LOADED).step(
            StateEstimate(0.0, q, qd, np.ones(3, bool), np.ones(3, bool), EstimateFlag.NONE), ref)
        v = ref.acceleration - K0 * (q - ref.position) - K1 * (qd - ref.velocity)   # xi = 0 at the first step
        np.testing.assert_allclose(pinocchio_forward(q, qd, out.u), v, rtol=1e-9, atol=1e-9 * np.abs(v).max())


def test_actuator_mass_enters_the_law_as_rotor_inertia_on_the_state():
    """With the rotors' inertia m_r (the bench's 0.0069, 0.11, 0.11 kg m^2), Eq. 7.34 on M + diag m_r linearizes
    the chain with rotors exactly; the law without them leaves q_dd off by up to m_r / (M + m_r) of v."""
    rotor = np.array([0.0068607, 0.1097712, 0.1097712])
    rng = np.random.default_rng(4)
    for _ in range(10):
        q, qd = rng.uniform(-0.5, 0.5, 3), rng.uniform(-2, 2, 3)
        ref = Reference(q + rng.normal(0, 0.05, 3), qd + rng.normal(0, 0.5, 3), rng.normal(0, 5, 3))
        est = StateEstimate(0.0, q, qd, np.ones(3, bool), np.ones(3, bool), EstimateFlag.NONE)
        v = ref.acceleration - K0 * (q - ref.position) - K1 * (qd - ref.velocity)
        heavy = R3rtController(MODEL, LOADED, actuator_mass=rotor).step(est, ref)
        np.testing.assert_allclose(pinocchio_forward(q, qd, heavy.u, rotor), v, rtol=1e-9,
                                   atol=1e-9 * np.abs(v).max())
        light = R3rtController(MODEL, LOADED).step(est, ref)
        assert np.abs(pinocchio_forward(q, qd, light.u, rotor) - v).max() > 0.1 * np.abs(v).max()
    for bad in ([1.0, 2.0], [0.1, -0.1, 0.1], [0.1, np.nan, 0.1]):
        with pytest.raises(ValueError, match="actuator_mass"):
            R3rtController(MODEL, LOADED, actuator_mass=bad)


def test_error_obeys_eq_7_35_on_the_pinocchio_plant():
    """Controller on tail_dynamics, plant on Pinocchio: the error follows Eq. 7.35 up to the zero-order hold.

    Bound: the held command lags the state by dt/2 on average, so the closed loop's poles move by
    ~omega_n^2 dt / 2 relative to omega_n (omega_n dt / 2 = 0.017 for K0 = 1200) -- 3 % of the initial error,
    plus the RK4 error (dt^4) and the model agreement with Pinocchio (1e-9, tail_dynamics tests)."""
    log = _run(MODEL, true_state(3), t_end=0.5, plant=PinocchioPlant(MODEL, E0))
    assert np.all(log.status == STATUS_OK)
    e = log.q - log.ref
    dev = np.abs(e - eq_7_35(log.t, E0)).max(axis=0)
    assert np.all(dev < 0.03 * np.abs(E0).max()), np.degrees(dev)


HEAVY = replace(MODEL, m_0=1.1 * MODEL.m_0, m_link=1.1 * MODEL.m_link, I_0=1.1 * MODEL.I_0,
                I_link=1.1 * MODEL.I_link)


def _static_offset():
    """PD rest offset on the 10 % heavier plant at the final pose: the unmodelled gravity load 0.1 g enters
    as an acceleration disturbance M^-1 (g_p - g) that the PD balances with K0 q~ (Eq. 7.34 at rest)."""
    M, _, g = r3rt.dynamics_terms(MODEL, Q_FINAL, np.zeros(3))
    g_p = r3rt.dynamics_terms(HEAVY, Q_FINAL, np.zeros(3))[2]
    return -np.linalg.solve(M, g_p - g) / K0


def test_pd_keeps_the_gravity_offset_integral_action_removes_it():
    """Plant 10 % heavier.  Without the integral the loop settles on the derived static offset (0.47 deg in
    roll at the text's K0 = 400; K0 = 1200 here); with it the offset decays with the triple closed-loop pole
    at -omega = -20 1/s: after 1 s the remainder is (1 + 20 + 200) e^-20 = 5e-7 of it, so the bound is set
    by the ZOH-limited agreement (1e-3 of the offset) plus round-off."""
    offset = _static_offset()
    pd = _run(HEAVY, true_state(3), t_end=1.6)
    np.testing.assert_allclose(pd.q[-1] - pd.ref[-1], offset, rtol=0.02, atol=np.radians(1e-3))  # + residual motion
    assert np.degrees(np.abs(offset[0])) > 0.1   # a real offset to remove
    pid = _run(HEAVY, true_state(3), t_end=1.6, control=LOADED)
    assert np.all(pid.status == STATUS_OK)
    assert np.abs(pid.q[-1] - pid.ref[-1]).max() < 1e-3 * np.abs(offset).max() + 1e-9
    # and during the motion the mismatch is a bounded disturbance: the error stays within the initial error
    # plus the PD offset of the peak disturbance 0.1 (M q_dd + C q_d + g) / K0 < 0.2 deg
    assert np.abs(pid.q - pid.ref).max() <= np.abs(E0).max() + np.radians(0.2)


def test_anti_windup_recovers_from_saturation_without_overshoot():
    """A 30 deg roll step with v clipped at 50 rad/s^2 (the loop saturates for ~0.3 s).  Two mechanisms may
    overshoot: braking at the acceleration limit (the PD alone, same limit, measured here) and the PID's
    zero at -lambda (linear closed loop (K0 s + K0 lambda) / (s + omega)^3: 24.9 % of a step, computed
    below).  With conditional integration the integrator holds while clipped, so the overshoot stays within
    the sum of the two; an integrator that keeps integrating through the saturation winds up far beyond
    it (checked: 29 deg against a 9 deg bound)."""
    from scipy import signal
    from tail_control.control.common import OuterLoop
    step = np.radians([30.0, 0.0, 0.0])
    def ref(t):
        return Reference(step, np.zeros(3), np.zeros(3))
    sat = replace(LOADED, acceleration_limit=50.0, integral_limit=1e6)
    lam = sat.integral_rate
    _, y = signal.step(([K0[0], K0[0] * lam], [1.0, K1[0], K0[0], K0[0] * lam]), T=np.linspace(0, 2, 20001))
    linear = (y.max() - 1.0) * np.degrees(step[0])

    def overshoot(controller):
        log = run_closed_loop(R3rtPlant(MODEL, np.zeros(3)), controller, ref, true_state(3), 1.5, sat.control_period)
        return np.degrees(log.q[:, 0].max() - step[0]), log

    pd, _ = overshoot(R3rtController(MODEL, replace(sat, integral_action=False)))
    good, log = overshoot(R3rtController(MODEL, sat))
    assert np.all(log.status == STATUS_OK) and abs(log.q[-1, 0] - step[0]) < np.radians(0.01)
    assert good <= pd + linear, (good, pd, linear)

    class Windup(OuterLoop):
        def integrate(self, e, clipped):
            self.xi = self.xi + self.dt * e

    naive = R3rtController(MODEL, sat)
    naive.outer = Windup(naive.K0, naive.K1, sat, True)
    bad, _ = overshoot(naive)
    assert bad > 2 * (pd + linear), (bad, pd, linear)


def test_estimator_in_the_loop_tracks_within_quantization():
    """Encoders + ESCON voltages in the loop: Eq. 7.35 within the ZOH bound above plus a few encoder counts
    (pulley count / 6 per joint) and the speed noise through the gains."""
    log = _run(MODEL, r3rt_sensing(SENSORS, np.random.default_rng(11)))
    assert np.all(log.status == STATUS_OK)
    e = log.q - log.ref
    dev = np.abs(e - eq_7_35(log.t, E0)).max(axis=0)
    count = 2 * np.pi / 1024
    assert np.all(dev < 0.03 * np.abs(E0).max() + 3 * count * np.array([1, 1 / 6, 1 / 6])), np.degrees(dev)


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
    tau = G.T @ pin.rnea(PIN, PIN_DATA, G @ q, G @ qd, G @ qdd)   # Pinocchio's inverse dynamics
    np.testing.assert_allclose(T_HAND @ out.u, tau, rtol=1e-9, atol=1e-9)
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


def test_untested_fallbacks_singular_transmission_nan_estimate_wrong_reference(monkeypatch):
    """Each gives the safe command with its status and never raises."""
    import tail_control.control.r3rt as law
    q = np.radians([30.0, 10.0, -5.0])
    good = StateEstimate(0.0, q, np.zeros(3), np.ones(3, bool), np.ones(3, bool), EstimateFlag.NONE)
    # singular transmission (a cable pulley of zero radius; the model file refuses r_cbl = 0, so the matrix
    # is patched): no law and no gravity hold exist -> zeros, SINGULAR
    with monkeypatch.context() as m:
        m.setattr(law, "transmission_matrix", lambda model: np.diag([1.0, 0.0, 0.0]))
        out = R3rtController(MODEL, CONTROL).step(good, Reference(q, np.zeros(3), np.zeros(3)))
    assert out.status == STATUS_FALLBACK_SINGULAR and np.all(out.u == 0.0)
    # an estimate flagged valid that holds NaN: singular fallback with a finite command
    nan = StateEstimate(0.0, np.array([np.nan, 0.0, 0.0]), np.zeros(3), np.ones(3, bool), np.ones(3, bool),
                        EstimateFlag.NONE)
    out = R3rtController(MODEL, CONTROL).step(nan, Reference(q, np.zeros(3), np.zeros(3)))
    assert out.status == STATUS_FALLBACK_SINGULAR and np.all(np.isfinite(out.u))
    # a reference of the wrong shape (a USRT z reference): gravity hold at the estimate, SINGULAR
    out = R3rtController(MODEL, CONTROL).step(good, Reference(np.zeros(4), np.zeros(4), np.zeros(4)))
    assert out.status == STATUS_FALLBACK_SINGULAR
    np.testing.assert_allclose(out.u, gravity_hold(MODEL, q))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_plant_rejects_non_finite_input_and_state_naming_the_argument(bad):
    """R3rtPlant steps Eq. 6.4 through forward_dynamics, which names the bad argument (issue 12)."""
    plant = R3rtPlant(MODEL, np.zeros(3))
    with pytest.raises(ValueError, match=r"\bu\b.*finite"):
        plant.step(np.array([0.0, bad, 0.0]), 1e-3)
    with pytest.raises(ValueError, match=r"\bq\b.*finite"):
        R3rtPlant(MODEL, np.array([bad, 0.0, 0.0])).step(np.zeros(3), 1e-3)
    with pytest.raises(ValueError, match=r"\bqd\b.*finite"):
        R3rtPlant(MODEL, np.zeros(3), qd0=np.array([0.0, 0.0, bad])).step(np.zeros(3), 1e-3)
