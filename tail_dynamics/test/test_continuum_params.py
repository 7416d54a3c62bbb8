"""Continuum parameter files (Tables 4.1, 4.3): SI conversion and errors that name the key."""
import numpy as np
import pytest
import yaml

from tail_dynamics.continuum.params import load_model, model_from_dict
from tail_dynamics.params import ParameterError, config_dir


def _raw(kind):
    return yaml.safe_load((config_dir() / f"continuum_{kind}.yaml").read_text())


def test_tables_converted_to_si():
    cable, rod = load_model("cable"), load_model("rod")
    assert cable.n == 24 and rod.n == 16
    assert cable.L0 == pytest.approx(0.030) and cable.mass[0] == pytest.approx(1.669e-3)
    assert cable.EI_core == pytest.approx(2.1e11 * 5.743e-14)
    assert cable.GJ_core == pytest.approx(8e10 * 1.149e-13)
    assert cable.hole_radius == pytest.approx(0.0125)
    np.testing.assert_allclose(np.degrees(rod.element_angles), [0, 120, 240, 60, 180, 300])
    assert rod.element_end_disks.tolist() == [4, 4, 4, 8, 8, 8]
    assert rod.inertia_radial[4] == pytest.approx(3.894e-6)
    assert cable.friction_iterations == 3 and rod.friction_iterations == 6


@pytest.mark.parametrize("mutate,key", [
    (lambda r: r.pop("hole_radius"), "hole_radius"),
    (lambda r: r.update(hole_radius=[12.5, "kg"]), "hole_radius"),
    (lambda r: r.update(disk_mass=[[1.0, 2.0], "g"]), "disk_mass"),
    (lambda r: r.update(saturation_velocity=[0.0, "m/s"]), "saturation_velocity"),
    (lambda r: r.update(friction_iterations=[2.5, "-"]), "friction_iterations"),
    (lambda r: r.update(bending_damping=[-1.0, "N m^2 s"]), "bending_damping"),
    (lambda r: r.update(bogus=[1.0, "m"]), "bogus"),
])
def test_errors_name_the_key(mutate, key):
    raw = _raw("cable")
    mutate(raw)
    with pytest.raises(ParameterError, match=key):
        model_from_dict("cable", raw)


def test_rod_end_disk_out_of_range_names_the_key():
    raw = _raw("rod")
    raw["rod_end_disks"] = [[4, 4, 4, 8, 8, 9], "-"]
    with pytest.raises(ParameterError, match="rod_end_disks"):
        model_from_dict("rod", raw)
    with pytest.raises(ParameterError, match="torsion_damping"):
        model_from_dict("cable", {k: v for k, v in _raw("cable").items() if k != "torsion_damping"})
