"""Transmission model (section 8.1.4) against hand calculations."""
import numpy as np
import pytest
from tail_dynamics.params import ParameterError

from tail_drivers import transmission as tm
from tail_drivers.config import driver_config
from tail_dynamics import r3rt, usrt

R3 = r3rt.load_r3rt()
US = usrt.load_usrt()
TR3 = tm.load_transmission("r3rt", model=R3)
TUS = tm.load_transmission("usrt")


def test_ratios_by_hand():
    # R3RT roll: 15:1 gearbox x 3:1 spur/internal gear; bending: 15 x 2 per pulley radian,
    # pulley radius r_cbl = 25 mm -> 30 / 0.025 = 1200 rad per metre of cable.
    assert TR3.ratio == pytest.approx([45.0, 1200.0, 1200.0])
    # USRT: 15 / 0.017 m and 26 / 0.0245 m (spool diameters 34 and 49 mm)
    assert TUS.ratio == pytest.approx([15 / 0.017] * 3 + [26 / 0.0245] * 3)
    assert TR3.state_scale == pytest.approx([1.0, 0.15, 0.15])


def test_usrt_tension_to_current_by_hand():
    # 20 N on a 17 mm spool = 0.34 N m at the spool; / (15 x 0.81) = 27.98 mN m at the motor;
    # / 60.3 mN m/A = 0.4640 A (no motion: no friction offset, no inertia).
    u = np.array([20.0, 0, 0, 10.0, 0, 0])
    i = tm.motor_currents(TUS, u)
    assert i[0] == pytest.approx(20 * 0.017 / (15 * 0.81) / 0.0603, rel=1e-12)
    assert i[0] == pytest.approx(0.4640, abs=1e-4)
    # segment 2: 10 N x 24.5 mm / (26 x 0.81) = 11.63 mN m; / 52.5 mN m/A = 0.2216 A
    assert i[3] == pytest.approx(0.2216, abs=1e-4)
    assert i[1] == 0.0


def test_r3rt_roll_torque_with_rotor_inertia_and_friction():
    # tau = 2 N m, phi_dd = 10 rad/s^2, phi_d = 1 rad/s (motor at 45 rad/s > w_s = 20: full offset):
    # load 2 / (45 x 0.77) = 57.72 mN m; rotor 44e-7 kg m^2 x 450 rad/s^2 = 1.98 mN m;
    # (57.72 + 1.98) / 60.3 = 0.9900 A, + 0.15 A friction = 1.1400 A
    i = tm.motor_currents(TR3, [2.0, 0, 0], x_dd=[10.0, 0, 0], x_d=[1.0, 0, 0])
    expected = (2.0 / (45 * 0.77) + 44e-7 * 45 * 10.0) / 0.0603 + 0.15
    assert i[0] == pytest.approx(expected, rel=1e-12)
    assert i[0] == pytest.approx(1.1400, abs=1e-4)
    # slow motion: the offset ramps linearly, 45 x 0.2 / 20 = 0.45 of i_f
    slow = tm.motor_currents(TR3, [0, 0, 0], x_d=[0.2, 0, 0])
    assert slow[0] == pytest.approx(0.45 * 0.15, rel=1e-12)


def test_reflected_inertia_on_each_law_coordinate_by_hand():
    # USRT, per cable: 0.81 x (15 / 0.017)^2 x 44e-7 = 2.775 kg; 0.81 x (26 / 0.0245)^2 x 24.2e-7 = 2.208 kg
    assert tm.reflected_inertia(TUS) == pytest.approx([2.775] * 3 + [2.208] * 3, abs=1e-3)
    # R3RT, per state coordinate: roll motor 45 turns per rad, 0.77 x 45^2 x 44e-7 = 0.006861 kg m^2; a bend
    # motor 30 per pulley rad, the pulley 6 per joint rad: n_q = 180, 0.77 x 180^2 x 44e-7 = 0.1098 kg m^2
    assert tm.reflected_inertia(TR3) == pytest.approx([0.006861, 0.10977, 0.10977], rel=1e-3)
    # the law's coordinate is what the rotor's energy says: 1/2 J_r (n x_d)^2 = 1/2 m (x_d)^2 (eta aside)
    for tr, scale in ((TUS, np.ones(6)), (TR3, TR3.state_scale)):
        n = tr.ratio * scale
        assert tm.reflected_inertia(tr) == pytest.approx(tr.efficiency * tr.rotor_inertia * n * n, rel=1e-12)


def test_inverse_is_exact():
    rng = np.random.default_rng(1)
    for tr in (TR3, TUS):
        n = tr.n_motors
        u, xdd, xd = rng.normal(0, 5, n), rng.normal(0, 3, n), rng.normal(0, 0.05, n)
        i = tm.motor_currents(tr, u, xdd, xd)
        assert tm.actuator_inputs(tr, i, xdd, xd) == pytest.approx(u, rel=1e-12, abs=1e-12)


def test_power_balance():
    # electrical-side mechanical power k_t i w_m equals output power u x_d / eta (no friction, no inertia)
    xd = np.array([0.3, -0.02, 0.05, 0.01, -0.04, 0.02])
    u = np.array([12.0, 5.0, 30.0, 8.0, 6.0, 15.0])
    tr = TUS
    i = tm.motor_currents(tr, u)
    w = tm.motor_velocities(tr, xd)
    assert np.sum(tr.torque_constant * i * w) == pytest.approx(np.sum(u * xd / tr.efficiency), rel=1e-12)


def test_r3rt_kinematics_and_joint_torques():
    q, qd, qdd = np.array([0.1, 0.2, -0.1]), np.array([1.0, 0.5, -0.3]), np.array([2.0, 1.0, 3.0])
    _, xd, _ = tm.actuator_kinematics(TR3, R3, q, qd, qdd)
    assert xd == pytest.approx([1.0, 0.5 * 0.15, -0.3 * 0.15])
    # segment 1 bending motor: 30 x pulley rate (6 beta_dot = 3 rad/s) = 90 rad/s
    assert tm.motor_velocities(TR3, xd)[1] == pytest.approx(90.0)
    # joint torque Q = T u
    Q = np.array([1.0, 0.9, 0.3])
    assert tm.joint_torques_to_inputs(TR3, Q) == pytest.approx([1.0, 6.0, 2.0])
    with pytest.raises(ValueError, match="R3RT"):
        tm.joint_torques_to_inputs(TUS, np.zeros(12))


def test_usrt_kinematics_against_finite_differences():
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.normal(0, 0.1, 12), rng.normal(0, 0.5, 12), rng.normal(0, 2.0, 12)
    x, xd, xdd = tm.actuator_kinematics(TUS, US, q, qd, qdd)
    h = 1e-5
    # x(t) along q(t) = q + qd t + qdd t^2 / 2: x_d = dx/dt, x_dd = d^2x/dt^2 at t = 0
    def x_at(t):
        return -usrt.cable_displacements(US, q + qd * t + 0.5 * qdd * t * t)
    assert x == pytest.approx(x_at(0.0), abs=1e-15)
    assert xd == pytest.approx((x_at(h) - x_at(-h)) / (2 * h), rel=1e-6, abs=1e-10)
    assert xdd == pytest.approx((x_at(h) - 2 * x_at(0.0) + x_at(-h)) / h ** 2, rel=1e-3, abs=1e-6)


def test_r3rt_ratios_agree_with_the_sensor_model():
    # the estimator's speed ratios (sensors.yaml) and the transmission must describe the same gears
    from tail_control.config import load_sensor_parameters
    from tail_control.estimation.r3rt import motor_speed_ratios
    params, _ = load_sensor_parameters()
    per_state = motor_speed_ratios(params)                   # motor rad/s per state rate
    assert TR3.ratio * TR3.state_scale == pytest.approx(per_state, rel=1e-12)


def test_bad_parameters_name_the_key(tmp_path):
    bad = tmp_path / "t.yaml"
    bad.write_text("usrt:\n  gearbox_ratio: [[15, 15, 15, 26, 26], '-']\n")
    with pytest.raises(ParameterError, match="gearbox_ratio|missing"):
        tm.load_transmission("usrt", bad)
    text = driver_config("transmission.yaml").read_text().replace("[[0.81, 0.81", "[[1.2, 0.81")
    bad.write_text(text)
    with pytest.raises(ParameterError, match="efficiency"):
        tm.load_transmission("usrt", bad)
    with pytest.raises(ValueError, match="NaN"):
        tm.motor_currents(TUS, [np.nan, 0, 0, 0, 0, 0])
