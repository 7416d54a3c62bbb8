"""Qualitative findings of section 6.2.5 that the simulated case studies must reproduce."""
import numpy as np
import pytest

from tail_dynamics.studies.usrt import DT, T_SETTLE, T_START, bend_plan, roll_plan, run_case
from tail_dynamics.usrt import load_usrt

MODEL = load_usrt()


def case(plan_fn, *args, T0f):
    t = np.arange(0.0, T_START + T0f + T_SETTLE, DT)
    return run_case(MODEL, *plan_fn(t, *args, T0f), t)


@pytest.fixture(scope="module")
def rolls():
    return {k0: case(roll_plan, k0, T0f=0.6) for k0 in (0.0, 90.0, 180.0)}


def test_roll_from_zero_pitch_has_the_largest_secondary_loading(rolls):
    """Fig. 6.14 (kappa_0 = 90 deg): both acceleration and deceleration act against gravity,
    giving the highest peaks of F_y, F_z, M_y and M_z of the three roll sets."""
    for name in ("F_y", "F_z", "M_y", "M_z"):
        peak = {k0: np.abs(c[name]).max() for k0, c in rolls.items()}
        assert peak[90.0] > max(peak[0.0], peak[180.0]), name


def test_rolls_from_opposite_pitch_load_with_opposite_signs(rolls):
    """Figs. 6.13 vs 6.15: F_y, F_z, M_y, M_z of opposite sign, unequal magnitude."""
    for name in ("F_y", "F_z", "M_y", "M_z"):
        a = rolls[0.0][name] - rolls[0.0][name][0]
        b = rolls[180.0][name] - rolls[180.0][name][0]
        assert np.corrcoef(a, b)[0, 1] < -0.5, name
        assert abs(np.abs(a).max() - np.abs(b).max()) > 0.02 * np.abs(a).max(), name
    # F_x stays the smallest force component (the COM is not moved along the tail axis)
    for c in rolls.values():
        assert np.abs(c["F_x"]).max() < 0.5 * min(np.abs(c["F_y"]).max(), np.abs(c["F_z"]).max())


def test_yaw_bending_loading_as_described():
    """Figs. 6.9-6.10: F_z negligible next to F_x, F_y; M_z the main dynamic moment; the
    150 deg bend in 0.5 s loads less than 90 deg in 0.3 s at the same mean rate."""
    fast90 = case(bend_plan, "yaw", 15.0, T0f=0.3)
    fast150 = case(bend_plan, "yaw", 25.0, T0f=0.5)
    peak = {n: np.abs(fast90[n]).max() for n in ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")}
    assert peak["F_z"] < 0.25 * min(peak["F_x"], peak["F_y"])
    assert peak["M_z"] > max(peak["M_x"], peak["M_y"])
    for name in ("F_x", "F_y", "M_z"):
        assert np.abs(fast150[name]).max() < peak[name], name
