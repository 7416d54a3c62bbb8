"""Actuation transmission between motor currents and tail inputs (dissertation section 8.1.4).

Every motor k drives one *actuator coordinate* x_k, the coordinate whose generalized
force is the tail input u_k:

* R3RT (section 5.1.4, Eq. 6.32): u = (tau, T_1, T_2); x = (phi, 6 r_cbl beta_1,
  6 r_cbl beta_2), i.e. x = T q with T = diag(1, 6 r_cbl, 6 r_cbl).  The roll motor
  turns 15 x 3 = 45 times phi; a bending motor turns 15 x 2 = 30 times its pulley,
  whose radius is r_cbl and which turns by the segment bend 6 beta_l, so its angle
  is 30 x_l / r_cbl.
* USRT (section 5.2.4): u = (T_1..T_6); x_k is the cable wound onto spool k [m],
  x = -delta(q) (Eq. 6.59: the spools pay out what the tail path lengthens).  Motor
  angle = N_k x_k / r_k with gearbox N = 15 (segment 1) or 26 (segment 2) and spool
  radius r_k = 17 or 24.5 mm (diameters 34 and 49 mm).

So motor angle theta_k = n_k x_k with a constant ratio n_k (rad per rad or per m), and
positive current pulls (winds the cable in, or drives the roll positive).  With
torque constant k_t, rotor inertia J_r, gearbox efficiency eta and the empirical
friction offset of section 8.1.4 (current i_f, ramped over the motor speed w_s):

    i_k = ( u_k / (eta_k n_k) + J_r,k n_k x_dd_k ) / k_t,k + i_f,k sat(n_k x_d_k / w_s,k)   (forward)
    u_k = eta_k n_k ( k_t,k (i_k - i_f,k sat(n_k x_d_k / w_s,k)) - J_r,k n_k x_dd_k )        (inverse)

The inverse is exact: the emulator turns the firmware's current outputs into the
tail inputs through it, and the driver turns commanded inputs into currents through
the forward map.  One efficiency is used in both directions (a driving gearbox); a
back-driven gearbox passes eta u rather than u / eta: see doc/driver.md.  Velocity set
points of a kinematic trajectory (the chapter 6 experiments) are theta_dot = n x_dot.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tail_dynamics.params import (
    ParameterError,
    Spec,
    parse_parameters,
    read_parameter_file,
)

from tail_dynamics import r3rt, usrt

from .config import driver_config

TAILS = ("r3rt", "usrt")

_MOTOR = {
    "torque_constant": Spec("torque_constant", positive=True, doc="motor torque constant k_t"),
    "rotor_inertia": Spec("inertia", nonnegative=True, doc="rotor inertia J_r"),
    "efficiency": Spec("dimensionless", positive=True, doc="gear train efficiency eta (0, 1]"),
    "friction_current": Spec("current", nonnegative=True, doc="friction-compensation current i_f"),
    "friction_speed": Spec("angular_velocity", positive=True, doc="motor speed over which i_f ramps in"),
    "gearbox_ratio": Spec("dimensionless", positive=True, doc="motor gearbox reduction"),
}


def _schema(n: int, extra: dict[str, Spec]) -> dict[str, Spec]:
    return {k: Spec(s.dimension, (n,), s.positive, s.nonnegative, s.doc) for k, s in {**_MOTOR, **extra}.items()}


SCHEMAS = {
    "r3rt": _schema(3, {"output_stage_ratio": Spec("dimensionless", positive=True,
                                                     doc="spur/internal (roll) or pinion/bevel (bending) reduction")}),
    "usrt": _schema(6, {"spool_diameter": Spec("length", positive=True, doc="cable spool diameter")}),
}


@dataclass(frozen=True, eq=False)
class Transmission:
    """Per-motor constants of the module doc, SI units, one entry per motor (tail input order)."""

    tail: str
    ratio: np.ndarray            #: n_k, motor angle per actuator coordinate [rad/rad or rad/m]
    torque_constant: np.ndarray  #: k_t [N m/A]
    rotor_inertia: np.ndarray    #: J_r [kg m^2]
    efficiency: np.ndarray       #: eta [-]
    friction_current: np.ndarray  #: i_f [A]
    friction_speed: np.ndarray   #: w_s [rad/s]
    #: actuator coordinate per state coordinate (R3RT: diag of T, Eq. 6.32); None for the USRT,
    #: whose x = -delta(q) is nonlinear
    state_scale: np.ndarray | None = None

    def __post_init__(self):
        n = len(self.ratio)
        for key in ("torque_constant", "rotor_inertia", "efficiency", "friction_current", "friction_speed"):
            if np.shape(getattr(self, key)) != (n,):
                raise ParameterError(f"Transmission: '{key}' must have one value per motor ({n})")
        if np.any(self.efficiency > 1.0):
            raise ParameterError(f"Transmission: 'efficiency' must be in (0, 1], got {self.efficiency}")

    @property
    def n_motors(self) -> int:
        return len(self.ratio)

    def friction_offset(self, x_d) -> np.ndarray:
        """i_f sat(n x_d / w_s) [A]: the friction-compensation current for actuator rates x_d."""
        return self.friction_current * np.clip(self.ratio * np.asarray(x_d, dtype=float) / self.friction_speed,
                                               -1.0, 1.0)


def _vector(value, n: int, what: str) -> np.ndarray:
    arr = np.zeros(n) if value is None else np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"transmission: {what} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"transmission: {what} contains NaN or inf: {arr}")
    return arr


def motor_currents(tr: Transmission, inputs, x_dd=None, x_d=None) -> np.ndarray:
    """Current set points [A] producing the tail inputs u (module doc, forward map).

    ``x_dd`` [actuator units/s^2] adds the rotor-inertia current, ``x_d`` the friction
    offset in the direction of motion; either may be omitted (zero).
    """
    n = tr.n_motors
    u, xdd, xd = _vector(inputs, n, "inputs"), _vector(x_dd, n, "x_dd"), _vector(x_d, n, "x_d")
    torque = u / (tr.efficiency * tr.ratio) + tr.rotor_inertia * tr.ratio * xdd
    return torque / tr.torque_constant + tr.friction_offset(xd)


def actuator_inputs(tr: Transmission, currents, x_dd=None, x_d=None) -> np.ndarray:
    """Tail inputs u produced by motor currents [A] (module doc, inverse map)."""
    n = tr.n_motors
    i, xdd, xd = _vector(currents, n, "currents"), _vector(x_dd, n, "x_dd"), _vector(x_d, n, "x_d")
    torque = tr.torque_constant * (i - tr.friction_offset(xd)) - tr.rotor_inertia * tr.ratio * xdd
    return tr.efficiency * tr.ratio * torque


def reflected_inertia(tr: Transmission) -> np.ndarray:
    """The rotors' inertia on the coordinates of the tail's inner-loop law, one value per motor.

    A motor turning theta = n x obeys J_r theta_dd = k_t i - u / (eta n), so the input it delivers is
    eta n k_t i - eta n^2 J_r x_dd: eta n^2 J_r [kg] rides on each actuator coordinate.  The USRT's law
    works on its cables (x = -delta(q)): eta n^2 J_r per cable.  The R3RT's law works on the state
    q = T^-1 x (Eq. 6.32, ``state_scale`` = diag T): eta (n s)^2 J_r [kg m^2] per state coordinate, the
    diag(eta n_q^2 J_r) the emulated R3RT adds to M (Eq. 6.4 with the rotors)."""
    n = tr.ratio if tr.state_scale is None else tr.ratio * tr.state_scale
    return tr.efficiency * n ** 2 * tr.rotor_inertia


def motor_velocities(tr: Transmission, x_d) -> np.ndarray:
    """Motor shaft speeds [rad/s] for actuator rates x_d (velocity set points)."""
    return tr.ratio * _vector(x_d, tr.n_motors, "x_d")


def motor_angles(tr: Transmission, x) -> np.ndarray:
    """Motor shaft angles [rad] for actuator coordinates x (zero at the extended tail)."""
    return tr.ratio * _vector(x, tr.n_motors, "x")


def actuator_coordinates(tr: Transmission, motor_angle) -> np.ndarray:
    """Actuator coordinates x from motor shaft angles (inverse of :func:`motor_angles`)."""
    return _vector(motor_angle, tr.n_motors, "motor angles") / tr.ratio


def actuator_kinematics(tr: Transmission, model, q, qd, qdd=None):
    """(x, x_d, x_dd) of the actuator coordinates along a tail trajectory (q, qd, qdd).

    R3RT: x = T q exactly.  USRT: x = -delta(q), x_d = -J qd and x_dd = -(J qdd + J_dot qd),
    with J_dot qd a central difference of J(q) along qd (error O(h^2), h = 1e-6 s).
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    qdd = np.zeros_like(qd) if qdd is None else np.asarray(qdd, dtype=float)
    if tr.tail == "r3rt":
        s = tr.state_scale
        return s * q, s * qd, s * qdd
    J = usrt.dynamics_terms(model, q, qd).J_delta
    h = 1e-6
    dJ = (usrt.dynamics_terms(model, q + h * qd, qd).J_delta
          - usrt.dynamics_terms(model, q - h * qd, qd).J_delta) / (2 * h)
    return -usrt.cable_displacements(model, q), -(J @ qd), -(J @ qdd + dJ @ qd)


def joint_torques_to_inputs(tr: Transmission, torques) -> np.ndarray:
    """R3RT inputs u = T^-1 Q for generalized forces Q on (phi, beta_1, beta_2) (Eq. 6.4).

    The USRT's 12 joint torques do not map to 6 tensions (T is 12x6): its inner loop
    computes tensions (section 7.3.2), so this raises ValueError for the USRT.
    """
    if tr.tail != "r3rt":
        raise ValueError("joint torques map to actuator inputs only for the R3RT; send USRT cable tensions")
    return _vector(torques, 3, "joint torques") / tr.state_scale


def transmission_from_mapping(tail: str, raw, source: str = "<dict>", model=None) -> Transmission:
    """Build the transmission of ``tail`` from its ``key: [value, unit]`` section.

    The R3RT needs the pulley radius r_cbl: from ``model`` or, if None, :func:`load_r3rt`.
    """
    if tail not in TAILS:
        raise ParameterError(f"{source}: unknown tail '{tail}', expected one of {TAILS}")
    p = parse_parameters(raw, SCHEMAS[tail], f"{source} [{tail}]")
    motor = {k: p[k] for k in ("torque_constant", "rotor_inertia", "efficiency", "friction_current",
                               "friction_speed")}
    if tail == "r3rt":
        model = r3rt.load_r3rt() if model is None else model
        scale = np.diag(r3rt.transmission_matrix(model)).copy()      # (1, 6 r_cbl, 6 r_cbl)
        pulley = np.array([1.0, model.r_cbl, model.r_cbl])           # roll: rad/rad; bending: per m of cable
        ratio = p["gearbox_ratio"] * p["output_stage_ratio"] / pulley
        return Transmission(tail, ratio, state_scale=scale, **motor)
    ratio = p["gearbox_ratio"] / (0.5 * p["spool_diameter"])
    return Transmission(tail, ratio, **motor)


def load_transmission(tail: str, path: str | Path | None = None, model=None) -> Transmission:
    """Read ``transmission.yaml`` (default: the package's config) and build ``tail``'s transmission."""
    path = Path(path) if path is not None else driver_config("transmission.yaml")
    raw = read_parameter_file(path)
    if not isinstance(raw, dict) or tail not in raw:
        raise ParameterError(f"{path}: needs a section '{tail}'")
    return transmission_from_mapping(tail, raw[tail], str(path), model)
