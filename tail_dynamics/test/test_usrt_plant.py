"""USRT plant: energy balance, symmetry of the case studies, accuracy of the 1 kHz step, bad input."""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tail_dynamics.trajectories import sine_acceleration
from tail_dynamics.usrt import (dynamics_terms, forward_dynamics, kinetic_energy, load_usrt,
                                normalized_base_wrench, plant_acceleration, plant_step,
                                potential_energy, static_equilibrium)
from tail_dynamics.usrt.cable_plant import simulate_spools
from tail_dynamics.usrt.planning import uniform_joint_plan

MODEL = load_usrt()
NO_INPUT = np.zeros(6)


def energy(m, x):
    return kinetic_energy(m, x[:12], x[12:]) + potential_energy(m, x[:12])


def free_motion(m, x0, t_end, **tol):
    def f(_, x):
        return np.r_[x[12:], forward_dynamics(m, x[:12], x[12:], NO_INPUT)]
    return solve_ivp(f, (0, t_end), x0, dense_output=False, t_eval=np.linspace(0, t_end, 41), **tol)


# a released, bent and moving tail that swings through the joint limit (beta up to ~40 deg)
X0 = np.r_[np.radians([20, 15, 10, -5, 10, 20, 15, -10, 20, 10, -20, 10]), np.linspace(-2, 2, 12)]


def test_energy_conserved_without_damping_or_input():
    m = dataclasses.replace(MODEL, c_dmp=np.zeros(6), c_lim=0.0)
    sol = free_motion(m, X0, 0.25, method="DOP853", rtol=1e-11, atol=1e-12)
    assert sol.status == 0
    E = np.array([energy(m, x) for x in sol.y.T])
    swing = np.ptp([kinetic_energy(m, x[:12], x[12:]) for x in sol.y.T])
    assert swing > 0.05                                  # energy really moves between forms
    assert np.max(np.abs(E - E[0])) < 1e-8 * swing


def test_energy_never_rises_with_damping():
    sol = free_motion(MODEL, X0, 0.25, method="DOP853", rtol=1e-11, atol=1e-12)
    E = np.array([energy(MODEL, x) for x in sol.y.T])
    assert np.all(np.diff(E) <= 1e-9)
    assert E[-1] < E[0] - 0.05                           # and it does dissipate


def bend_run(m, pitch: bool, final_deg: float, T0f=0.3, t_end=0.7):
    t = np.arange(0.0, t_end, 1e-3)
    x, xd, _ = sine_acceleration(t, 0.05, T0f, 0.0, np.radians(final_deg))
    z = np.zeros_like(t)
    plan = uniform_joint_plan(m, x, z, xd, z) if pitch else uniform_joint_plan(m, z, x, z, xd)
    q0 = static_equilibrium(m, plan.delta[0], plan.q[0])
    run = simulate_spools(m, t, plan.delta, plan.delta_dot, q0)
    W = np.array([normalized_base_wrench(m, q, qd, qdd) for q, qd, qdd in zip(run.q, run.qd, run.qdd)])
    return plan, run, W


def test_pitch_bending_keeps_yaw_at_zero():
    """The vertical plane is a symmetry plane of the tail (holes at 60/180/300 deg, springs at 0)."""
    plan, run, W = bend_run(MODEL, pitch=True, final_deg=15)
    assert np.degrees(np.abs(run.q[:, 6:]).max()) < 1e-8
    np.testing.assert_allclose(W[:, [1, 3, 5]], 0.0, atol=1e-9)   # F_y, M_x, M_z of the LC frame
    # and the pitch bend happened: segment net pitch within 5 deg of the plan at the end
    assert abs(np.degrees(run.q[-1, :3].sum() - plan.q[-1, :3].sum())) < 5


def test_yaw_bending_to_plus_and_minus_theta_mirrors_the_loading():
    _, run_p, W_p = bend_run(MODEL, pitch=False, final_deg=15)
    _, run_m, W_m = bend_run(MODEL, pitch=False, final_deg=-15)
    np.testing.assert_allclose(run_m.q[:, :6], run_p.q[:, :6], atol=1e-9)
    np.testing.assert_allclose(run_m.q[:, 6:], -run_p.q[:, 6:], atol=1e-9)
    mirror = np.array([1, -1, 1, -1, 1, -1])   # reflection y -> -y of the tail frame, in LC axes
    np.testing.assert_allclose(W_m, W_p * mirror, atol=1e-9 * np.abs(W_p).max())
    assert np.abs(W_p[:, 5]).max() > 0.3        # the yaw moment M_z is the dominant dynamic load


def test_one_khz_plant_matches_a_tight_reference_integration():
    """Semi-implicit Euler at 1 kHz vs Radau (rtol 1e-7) on the same spool commands."""
    t = np.arange(0.0, 0.3, 1e-3)
    th, thd, _ = sine_acceleration(t, 0.02, 0.25, 0.0, np.radians(15))
    z = np.zeros_like(t)
    plan = uniform_joint_plan(MODEL, z, th, z, thd)
    q0 = static_equilibrium(MODEL, plan.delta[0])
    run = simulate_spools(MODEL, t, plan.delta, plan.delta_dot, q0)

    def f(tt, x):
        th_, thd_, _ = sine_acceleration(tt, 0.02, 0.25, 0.0, np.radians(15))
        p = uniform_joint_plan(MODEL, 0.0, th_, 0.0, thd_)
        qdd, _ = plant_acceleration(MODEL, x[:12], x[12:], spool_position=p.delta[0],
                                    spool_velocity=p.delta_dot[0])
        return np.r_[x[12:], qdd]

    ref = solve_ivp(f, (0, t[-1]), np.r_[q0, np.zeros(12)], method="Radau", t_eval=t[::10],
                    rtol=1e-7, atol=1e-9)
    assert ref.status == 0
    err = np.abs(ref.y[:12].T - run.q[::10])
    assert np.degrees(err.max()) < 0.1                   # vs a 15 deg (20 deg peak) motion
    assert np.degrees(np.abs(run.q[:, 6:]).max()) > 14


def test_equilibrium_balances_segment_pitch():
    """Section 6.2.5: segment 1 pitch angles are not zero at rest, but their sum nearly is."""
    q0 = static_equilibrium(MODEL, np.zeros(6))
    assert np.degrees(np.abs(q0[:3]).max()) > 1.0
    assert abs(np.degrees(q0[:3].sum())) < 0.3
    np.testing.assert_allclose(plant_acceleration(MODEL, q0, np.zeros(12),
                                                  spool_position=np.zeros(6))[0], 0, atol=1e-6)


def test_tension_input_step_follows_the_dynamics():
    q, qd = np.radians(np.r_[[5] * 6, [3] * 6]), np.zeros(12)
    u = np.array([10.0, 5.0, 5.0, 8.0, 5.0, 5.0])
    h = 1e-8   # the implicit damping (M + h B) is negligible against M at this h
    step = plant_step(MODEL, q, qd, h, tensions=u)
    np.testing.assert_allclose((step.qd - qd) / h, forward_dynamics(MODEL, q, qd, u), rtol=1e-3)
    np.testing.assert_array_equal(step.tensions, u)


@pytest.mark.parametrize("kwargs, message", [
    (dict(tensions=[1, 2, 3, -1, 0, 0]), "must be >= 0"),
    (dict(tensions=[1, 2, np.nan, 1, 0, 0]), "NaN"),
    (dict(tensions=[1, 2, 3]), "shape"),
    (dict(spool_position=np.full(6, np.inf)), "NaN or inf"),
    (dict(tensions=np.ones(6), spool_position=np.zeros(6)), "either tensions or spool_position"),
    (dict(), "either tensions or spool_position"),
])
def test_bad_commands_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        plant_step(MODEL, np.zeros(12), np.zeros(12), 1e-3, **kwargs)


@pytest.mark.parametrize("q, message", [
    (np.r_[np.nan, np.zeros(11)], "NaN"),
    (np.r_[np.radians(61), np.zeros(11)], "physical range"),
    (np.r_[np.radians([46]), np.zeros(5), np.radians([46]), np.zeros(5)], "physical range"),
    (np.r_[np.radians([170]), np.zeros(5), np.radians([170]), np.zeros(5)], "physical range"),
    (np.zeros(11), "shape"),
])
def test_bad_states_raise(q, message):
    with pytest.raises(ValueError, match=message):
        dynamics_terms(MODEL, q, np.zeros(len(q)))


def test_diverging_step_raises_instead_of_returning_nan():
    with pytest.raises(ValueError, match="physical range|NaN"):
        plant_step(MODEL, np.zeros(12), np.zeros(12), 0.2, tensions=[5e4, 0, 0, 0, 0, 0])


def _step_map_radius(model, q, qd, tensions, substeps):
    """Spectral radius of the Jacobian of one default 1 ms plant_step (central differences)."""
    x0 = np.r_[q, qd]

    def step(x):
        out = plant_step(model, x[:12], x[12:], 1e-3, tensions=tensions, substeps=substeps)
        return np.r_[out.q, out.qd]
    jac = np.column_stack([(step(x0 + e) - step(x0 - e)) / 2e-8 for e in 1e-8 * np.eye(24)])
    return np.abs(np.linalg.eigvals(jac)).max()


@pytest.mark.parametrize("case", ["rest", "deep_in_joint_limits", "friction_near_stick"])
def test_default_step_is_stable_in_stiff_states(case):
    """One sub-step per 1 ms is as stable as four: the stiff loads are taken implicitly.

    Linearized at rest the plant has over-damped modes up to ~6100 1/s (joint damping on the
    light links) and, with every joint 5 deg into its limit, oscillations near 860 rad/s;
    belt friction near zero sliding speed adds a stiff damping u mu psi / v_sat.  An explicit
    1 ms step would amplify these (|1 - 6.1| > 1); the default step's growth factor must match
    that of the 4x finer step (the physics) and not exceed 1 beyond the slow physical modes.
    """
    model, qd, u = MODEL, np.zeros(12), np.full(6, 5.0)
    q = np.zeros(12)
    if case == "deep_in_joint_limits":
        q = np.full(12, np.arctan(np.tan(MODEL.beta_lim + np.radians(5.0)) / np.sqrt(2.0)))
    elif case == "friction_near_stick":
        model = dataclasses.replace(MODEL, mu_friction=0.1)
        q = np.radians(np.r_[np.zeros(6), np.full(6, 15.0)])
        qd = np.radians(np.r_[np.zeros(6), np.full(6, 1.0)])   # cable speeds ~ v_sat / 2
        u = np.full(6, 20.0)
    r1 = _step_map_radius(model, q, qd, u, 1)
    r4 = _step_map_radius(model, q, qd, u, 4)
    assert r1 < 1.0 + 2e-3 and abs(r1 - r4) < 2e-3, (r1, r4)
