"""Parameters of the cable- and rod-driven continuum robots (Tables 4.1 and 4.3).

One frozen :class:`ContinuumModel` serves both robots.  The differences are data:
``dofs`` (3 coordinates beta, gamma, epsilon per subsegment for cables, 2 for
rods, Eq. 4.5), the transmission element angles alpha_k and the disk N_k at which
each element ends, and the elastic constants (torsion only for cables, rod bending
only for rods).  Values are SI, converted once by :mod:`tail_dynamics.params`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..params import ParameterError, Spec, config_dir, load_parameters, parse_parameters

N_DISKS = 8

CABLE = "cable"
ROD = "rod"

_COMMON = {
    "subsegment_length": Spec("length", positive=True, doc="L_0, disk spacing"),
    "disk_mass": Spec("mass", (N_DISKS,), positive=True, doc="m_i,bdy per disk"),
    "disk_inertia_radial": Spec("inertia", (N_DISKS,), positive=True, doc="I_xx per disk"),
    "disk_inertia_axial": Spec("inertia", (N_DISKS,), positive=True, doc="I_zz per disk"),
    "core_second_moment": Spec("second_moment_area", positive=True, doc="J_xx,core"),
    "core_youngs_modulus": Spec("pressure", positive=True, doc="E_core"),
    "hole_radius": Spec("length", positive=True, doc="r_hl"),
    "gravity": Spec("acceleration", nonnegative=True, doc="g along -x_0"),
    "friction_coefficient": Spec("dimensionless", nonnegative=True, doc="mu"),
    "saturation_velocity": Spec("velocity", positive=True, doc="d_sat"),
    "bending_damping": Spec("damping_bending", nonnegative=True, doc="c_bnd, Eq. 4.42"),
    "friction_iterations": Spec("dimensionless", positive=True, doc="friction iterations"),
    "time_step": Spec("time", positive=True, doc="fixed RK4 step"),
}

SCHEMAS = {
    CABLE: {
        **_COMMON,
        "core_polar_moment": Spec("second_moment_area", positive=True, doc="J_zz,core"),
        "core_shear_modulus": Spec("pressure", positive=True, doc="G_core"),
        "cable_angles": Spec("angle", (3,), doc="alpha_k, Eq. 4.17"),
        "torsion_damping": Spec("damping_angular", nonnegative=True, doc="c_tor, Eq. 4.42"),
    },
    ROD: {
        **_COMMON,
        "rod_second_moment": Spec("second_moment_area", positive=True, doc="J_xx,rod"),
        "rod_youngs_modulus": Spec("pressure", positive=True, doc="E_rod"),
        "rod_angles": Spec("angle", (6,), doc="alpha_k, Eq. 4.22"),
        "rod_end_disks": Spec("dimensionless", (6,), positive=True, doc="N_k"),
        "contact_regularization": Spec("dimensionless", nonnegative=True,
                                       doc="rho, Tikhonov weight of the Eq. 4.51 least squares"),
    },
}


@dataclass(frozen=True, eq=False)
class ContinuumModel:
    """Frozen parameters of one continuum robot, SI units.

    kind: ``"cable"`` or ``"rod"``; dofs: coordinates per subsegment (3 or 2).
    element_angles, element_end_disks: alpha_k and N_k of the K cables or rods.
    EI_core, GJ_core, EI_rod: bending/torsion rigidities (GJ_core = 0 for rods,
    EI_rod = 0 for cables).
    """

    kind: str
    dofs: int
    L0: float
    mass: np.ndarray
    inertia_radial: np.ndarray
    inertia_axial: np.ndarray
    EI_core: float
    GJ_core: float
    EI_rod: float
    hole_radius: float
    element_angles: np.ndarray
    element_end_disks: np.ndarray
    gravity: float
    mu: float
    d_sat: float
    c_bnd: float
    c_tor: float
    friction_iterations: int
    time_step: float
    contact_regularization: float = 0.0

    @property
    def n_disks(self) -> int:
        return N_DISKS

    @property
    def n(self) -> int:
        """Number of state coordinates (24 cable, 16 rod; Eq. 4.5)."""
        return self.dofs * N_DISKS

    @property
    def n_elements(self) -> int:
        return len(self.element_angles)

    def with_(self, **changes) -> "ContinuumModel":
        """A copy with some fields changed (e.g. ``mu=0.0`` or ``c_bnd=0.0``)."""
        return replace(self, **changes)


def model_from_values(kind: str, v: dict) -> ContinuumModel:
    """Build the model from SI values validated against ``SCHEMAS[kind]``."""
    iterations = v["friction_iterations"]
    if iterations != int(iterations):
        raise ParameterError(f"parameter 'friction_iterations' must be an integer, got {iterations}")
    common = dict(
        kind=kind, L0=v["subsegment_length"], mass=v["disk_mass"],
        inertia_radial=v["disk_inertia_radial"], inertia_axial=v["disk_inertia_axial"],
        EI_core=v["core_youngs_modulus"] * v["core_second_moment"],
        hole_radius=v["hole_radius"], gravity=v["gravity"], mu=v["friction_coefficient"],
        d_sat=v["saturation_velocity"], c_bnd=v["bending_damping"],
        friction_iterations=int(iterations), time_step=v["time_step"])
    if kind == CABLE:
        return ContinuumModel(
            dofs=3, GJ_core=v["core_shear_modulus"] * v["core_polar_moment"], EI_rod=0.0,
            element_angles=v["cable_angles"],
            element_end_disks=np.full(3, N_DISKS, dtype=np.int64),
            c_tor=v["torsion_damping"], **common)
    ends = v["rod_end_disks"]
    if np.any(ends != np.round(ends)) or np.any(ends < 2) or np.any(ends > N_DISKS):
        raise ParameterError(
            f"parameter 'rod_end_disks' must hold integers in 2..{N_DISKS}, got {ends.tolist()}")
    return ContinuumModel(
        dofs=2, GJ_core=0.0, EI_rod=v["rod_youngs_modulus"] * v["rod_second_moment"],
        element_angles=v["rod_angles"], element_end_disks=ends.astype(np.int64),
        c_tor=0.0, contact_regularization=v["contact_regularization"], **common)


def load_model(kind: str, path: str | Path | None = None) -> ContinuumModel:
    """Load ``ros_ws/config/continuum_<kind>.yaml`` (or ``path``) into a model."""
    if kind not in SCHEMAS:
        raise ParameterError(f"unknown continuum robot kind {kind!r}; known: {sorted(SCHEMAS)}")
    path = Path(path) if path is not None else config_dir() / f"continuum_{kind}.yaml"
    return model_from_values(kind, load_parameters(path, SCHEMAS[kind]))


def model_from_dict(kind: str, raw: dict, source: str = "<dict>") -> ContinuumModel:
    """Build a model from a mapping of ``key: [value, unit]`` (same keys as the YAML)."""
    return model_from_values(kind, parse_parameters(raw, SCHEMAS[kind], source))
