"""Signal helpers of the continuum study on signals with known answers."""
import numpy as np

from tail_dynamics.studies.continuum import disk_differences, dominant_frequencies, first_drop_and_return


def test_drop_and_return_times_of_a_released_oscillator_with_a_wiggle():
    t = np.arange(0.0, 2.0, 2e-4)
    f = 4.0                                       # drop = half period, return = half period
    x = -1.0 + np.cos(2 * np.pi * f * t) + 0.05 * np.sin(2 * np.pi * 60.0 * t)
    drop, ret = first_drop_and_return(t, x)
    assert abs(drop - 0.125) < 5e-3 and abs(ret - 0.125) < 5e-3   # wiggle shifts the extremum 4 ms


def test_dominant_frequencies_of_two_tones():
    t = np.arange(0.0, 2.0, 2e-4)
    x = 3.0 + 2.0 * np.sin(2 * np.pi * 4.03 * t) + 0.3 * np.sin(2 * np.pi * 25.4 * t)
    f1, f2 = dominant_frequencies(t, x)
    assert abs(f1 - 4.03) < 0.1 and abs(f2 - 25.4) < 0.1


def test_disk_differences_in_mm_and_percent_of_distance_from_base():
    ref = np.array([[0.0, 0.0, 0.03], [0.0, 0.0, 0.06]])
    d, pct = disk_differences(ref + [[0.0, 0.0003, 0.0], [0.0004, 0.0, 0.0]], ref)
    np.testing.assert_allclose(d, [3e-4, 4e-4])
    np.testing.assert_allclose(pct, [1.0, 2.0 / 3.0])
