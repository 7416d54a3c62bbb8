"""The physical side of the emulator: ESCON drivers, motors, gear trains and the tail.

One :class:`EmulatedTail` per tail kind advances everything behind the MCU's pins by
one plant period (1 kHz by default) from the MCU's outputs (:class:`MotorCommand`:
enable lines, mode, analog set points) and reports what the MCU's inputs would read
(:class:`RawReadings`).

* **USRT** (section 5.2): motor k is an inertia J_r driven by the ESCON current and
  loaded by its cable, J_r w_dot = k_t (i - i_f sat(w / w_s)) - T_k / (eta n_k) (the
  transmission of :mod:`tail_drivers.transmission`); the spool pays out
  s_k = -theta_k / n_k.  The cable tensions are those of the spool-commanded plant
  (tension-only spring-damper between spool and tail, :mod:`tail_dynamics.usrt.cable_plant`):
  ``plant_acceleration`` gives them at the start of a period, the drivers and motors
  are advanced over ``substeps`` sub-periods with the tensions held (the motor/cable
  mode is at ~120 rad/s, omega dt = 0.12 at 1 kHz), and ``plant_step`` moves the tail
  with the spools moving from s to s' at (s' - s) / dt.
* **R3RT** (section 5.1): the gear trains are stiff, so the rotors move with the tail:
  (M + diag(eta n_q^2 J_r)) q_dd = eta n_q k_t (i - i_f sat) - C q_d - g with n_q the
  motor angle per state coordinate (45, 180, 180), Eq. 6.4 with the rotor inertia
  added, symplectic Euler; the drivers run once per period.  The master's set points
  reach the ESCONs and the slave MCU's readings reach the master through the slip-ring
  link (:mod:`.slip_ring`, driven by :mod:`.device`).

The base wrench (F_T, M_T) is the load the mount applies on the tail, in the tail frame
about its origin (Eqs. 6.33-6.35, and Eqs. 6.90-6.91 turned back from the load-cell
frame with Eq. 6.89).  The rotors' own angular momentum is not in it (below 0.01 N m
for the case-study motions; doc/emulator.md).

Both tails have mechanical stops (:mod:`.stops`, ``joint_stop`` of emulator.yaml): after a period
a joint beyond its stop is put back on it, its velocity into the stop removed (inelastic), and the
period's acceleration, base wrench and inputs are those of the motion that happened, so a tail
driven into its stops stays inside the range where the model, the sensors and the wrench hold.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from tail_control.config import R3rtSensorParameters, UsrtSensorParameters
from tail_control.estimation import r3rt as r3rt_sensors
from tail_control.estimation import usrt_sensors

from tail_dynamics import r3rt, usrt
from tail_dynamics.params import ParameterError
from tail_dynamics.usrt.base_loading import base_wrench_kernel

from ..transmission import Transmission, reflected_inertia
from .escon import MODE_CURRENT, EsconBank, EsconParameters
from .params import EmulatorParameters
from .sensors import adc_counts, adc_voltage, encoder_counts, quantize
from .stops import r3rt_joint_stops, usrt_joint_stops


@dataclass
class MotorCommand:
    """What the MCU drives, per motor: enable line, ESCON mode, analog set point (A or rad/s)."""

    enabled: np.ndarray
    mode: np.ndarray
    setpoint: np.ndarray

    @classmethod
    def off(cls, n: int) -> MotorCommand:
        return cls(np.zeros(n, bool), np.full(n, MODE_CURRENT), np.zeros(n))


@dataclass(frozen=True)
class RawReadings:
    """What the MCU's inputs read at one sample.

    absolute_counts: R3RT MA3 10-bit counts (roll, pulley 1, pulley 2), else None;
    motor_counts: E4T incremental counts per motor; speed/current: ESCON analog outputs
    as ADC codes and the voltages those codes stand for; distances [m] and gyros
    [rad/s] (7, 3): the USRT's displacement sensors and link gyros, else None.
    """

    stamp: float
    absolute_counts: np.ndarray | None
    motor_counts: np.ndarray
    speed_codes: np.ndarray
    speed_voltages: np.ndarray
    current_codes: np.ndarray
    current_voltages: np.ndarray
    distances: np.ndarray | None = None
    gyros: np.ndarray | None = None


def escon_parameters(params: EmulatorParameters, tail: str, tr: Transmission) -> EsconParameters:
    e = params.escon
    t = getattr(params, tail)
    return EsconParameters(e["current_bandwidth"], e["velocity_bandwidth"], e["velocity_integral_corner"],
                           np.asarray(t["tuning_inertia"]), tr.torque_constant,
                           e["peak_current"], e["continuous_current"], e["thermal_time_constant"],
                           e["output_voltage"], np.asarray(t["stall_current"]))


class EmulatedTail(ABC):
    """Drivers, motors and tail of one kind; subclasses implement :meth:`_advance`."""

    tail = ""

    def __init__(self, model, tr: Transmission, sensors: R3rtSensorParameters, params: EmulatorParameters,
                 rng: np.random.Generator):
        if tr.tail != self.tail:
            raise ValueError(f"{type(self).__name__}: transmission is for '{tr.tail}', not '{self.tail}'")
        self.model, self.tr, self.params, self.rng = model, tr, params, rng
        self.escon_sensors = sensors      # the ESCON analog-output scaling of sensors.yaml [r3rt]
        self.escon = EsconBank(escon_parameters(params, self.tail, tr))
        n = tr.n_motors
        self.n_motors = n
        self.time = 0.0
        self.motor_angle = np.zeros(n)     #: [rad]
        self.motor_speed = np.zeros(n)     #: [rad/s]
        self.inputs = np.zeros(n)          #: tail inputs u applied over the last period
        self.wrench = np.zeros(6)          #: [N, N m] (F_T, M_T) at the start of the last period
        self.q = np.zeros(self.n_state)
        self.qd = np.zeros(self.n_state)
        self.qdd = np.zeros(self.n_state)
        self.joint_stop = float(getattr(params, self.tail)["joint_stop"])   #: [rad] (stops.py)

    n_state = 0

    @property
    def current(self) -> np.ndarray:
        """Actual motor currents [A]."""
        return self.escon.current

    def step(self, command: MotorCommand, dt: float) -> None:
        """Advance drivers, motors and tail by one plant period dt [s] under ``command``, then the stops."""
        q0, qd0 = self.q, self.qd          # _advance gives q, qd new arrays: these stay the period's start
        self._advance(command, float(dt))
        if self._stops(self.q, self.qd, self.joint_stop):     # False (nothing changed) inside the range
            self._stopped(q0, qd0, (self.qd - qd0) / dt)
        self.time += dt

    @abstractmethod
    def _advance(self, command: MotorCommand, dt: float) -> None:
        """Advance drivers, motors and tail by dt (R3rtTail, UsrtTail)."""

    @abstractmethod
    def _stopped(self, q0, qd0, qdd) -> None:
        """A stop acted over the period from (q0, qd0): take qdd (the acceleration that happened) as the
        period's, with its base wrench and inputs (R3rtTail, UsrtTail)."""

    def _check_stop(self, low: float, high: float, why: str) -> None:
        """``joint_stop`` of emulator.yaml [tail] must lie in (low, high) [rad], else ParameterError."""
        if not low < self.joint_stop < high:
            raise ParameterError(f"emulator.yaml [{self.tail}]: parameter 'joint_stop' must lie between "
                                 f"{np.degrees(low):.1f} and {np.degrees(high):.1f} deg ({why}), got "
                                 f"{np.degrees(self.joint_stop):.1f} deg")

    _STATE = ("q", "qd", "qdd", "motor_angle", "motor_speed", "inputs", "wrench")

    def warm_up(self) -> None:
        """Compile every kernel a step and a reading use (numba), then restore the state exactly.

        (A deep copy would not do: its model arrays are writable, a different numba type.)
        """
        saved = {k: getattr(self, k).copy() for k in self._STATE}
        escon = [a.copy() for a in (self.escon.current, self.escon.integral, self.escon.i2t)]
        rng, t = self.rng.bit_generator.state, self.time
        self.step(MotorCommand.off(self.n_motors), 1e-3)
        self.readings(0.0)
        for k, v in saved.items():
            setattr(self, k, v)
        self.escon.current[:], self.escon.integral[:], self.escon.i2t[:] = escon
        self.rng.bit_generator.state, self.time = rng, t

    def _analog(self, stamp: float) -> dict:
        s, e, bits = self.escon_sensors, self.params.escon, self.params.adc["bits"]
        vfs = s.escon_voltage_full_scale
        noise = self.rng.standard_normal((2, self.n_motors))
        speed = self.motor_speed * vfs / s.escon_speed_full_scale + s.speed_voltage_noise * noise[0]
        current = self.current * vfs / e["current_monitor_full_scale"] + e["current_voltage_noise"] * noise[1]
        sc, cc = adc_counts(speed, vfs, bits), adc_counts(current, vfs, bits)
        counts = encoder_counts(self.motor_angle, self.params.encoder["e4t_counts_per_rev"])
        return {"stamp": float(stamp), "motor_counts": counts, "speed_codes": sc,
                "speed_voltages": adc_voltage(sc, vfs, bits), "current_codes": cc,
                "current_voltages": adc_voltage(cc, vfs, bits)}

    @abstractmethod
    def readings(self, stamp: float) -> RawReadings:
        """The raw sensor values at ``stamp`` (R3rtTail, UsrtTail)."""


class R3rtTail(EmulatedTail):
    """R3RT with rigid gear trains (module doc)."""

    tail = "r3rt"
    n_state = 3

    def __init__(self, model, tr, sensors: R3rtSensorParameters, params, rng):
        super().__init__(model, tr, sensors, params, rng)
        self.n_q = tr.ratio * tr.state_scale                       # motor angle per state coordinate
        self.rotor = np.diag(reflected_inertia(tr))                 # eta n_q^2 J_r
        self._data = model.create_data()      # working memory of the model's fast paths
        # the stop must come before a pulley's half turn (6 beta_l = 180 deg): the single-turn MA3
        # encoders could not tell the bend beyond it
        self._check_stop(0.0, np.pi / r3rt.JOINTS_PER_SEGMENT, "a pulley turns by 6 beta_l < 180 deg")

    _stops = staticmethod(r3rt_joint_stops)

    def _advance(self, command: MotorCommand, dt: float) -> None:
        tr = self.tr
        current = self.escon.step(command.enabled, command.mode, command.setpoint, self.motor_speed, dt)
        # model terms and base wrench on the fast paths, in one data object (tail_dynamics/doc/model_data.md)
        d = r3rt.dynamics_terms_into(self.model, self._data, self.q, self.qd)
        drive = tr.efficiency * self.n_q * tr.torque_constant * (current - tr.friction_offset(tr.state_scale * self.qd))
        self.qdd = np.linalg.solve(d.M + self.rotor, drive - d.Cqd - d.g)
        r3rt.dynamics_and_base_wrench_into(self.model, self._data, self.q, self.qd, self.qdd)
        self.wrench = np.concatenate((d.F_T, d.M_T))
        self.inputs = (drive - self.rotor @ self.qdd) / tr.state_scale
        self.qd = self.qd + dt * self.qdd
        self.q = self.q + dt * self.qd
        self.motor_angle = self.n_q * self.q
        self.motor_speed = self.n_q * self.qd

    def _stopped(self, q0, qd0, qdd) -> None:
        # the rigid gear trains stop with the tail
        d = r3rt.dynamics_and_base_wrench_into(self.model, self._data, q0, qd0, qdd)
        self.wrench = np.concatenate((d.F_T, d.M_T))
        self.inputs = self.inputs + self.rotor @ (self.qdd - qdd) / self.tr.state_scale   # u = drive - rotor q_dd
        self.qdd = qdd
        self.motor_angle = self.n_q * self.q
        self.motor_speed = self.n_q * self.qd

    def readings(self, stamp: float) -> RawReadings:
        frame = r3rt_sensors.sensor_frame(self.escon_sensors, self.q, self.qd, stamp, 0)
        return RawReadings(absolute_counts=np.asarray(frame.encoder_counts, dtype=np.int64), **self._analog(stamp))


class UsrtTail(EmulatedTail):
    """USRT: motors on cable springs, spool-commanded cable plant (module doc)."""

    tail = "usrt"
    n_state = 12

    def __init__(self, model, tr, sensors: R3rtSensorParameters, params, rng,
                 usrt_sensor_params: UsrtSensorParameters):
        super().__init__(model, tr, sensors, params, rng)
        self.usrt_sensor_params = usrt_sensor_params
        self.geometry = usrt_sensors.sensor_geometry(usrt_sensor_params, model.beta_lim)
        self._data = model.create_data()      # plant_step_into's workspace (tail_dynamics/doc/model_data.md)
        self._check_stop(model.beta_lim, model.beta_max_state,
                         "beyond the joint limit beta_lim, inside the model's range beta_max_state")

    _stops = staticmethod(usrt_joint_stops)

    @property
    def spool_position(self) -> np.ndarray:
        """Cable paid out beyond the extended configuration [m] (s of the cable plant)."""
        return -self.motor_angle / self.tr.ratio

    def _advance(self, command: MotorCommand, dt: float) -> None:
        tr = self.tr
        s0 = self.spool_position
        self.qdd, tension = usrt.plant_acceleration(self.model, self.q, self.qd, spool_position=s0,
                                                    spool_velocity=-self.motor_speed / tr.ratio)
        # the kernel of usrt.base_wrench before its turn into the load-cell frame: (F_T, M_T) in the tail
        # frame (Eqs. 6.90-6.91); plant_acceleration has checked the state, and its qdd is finite
        self.wrench = base_wrench_kernel(self.model.packed, self.q, self.qd, self.qdd)
        self.inputs = tension
        load = tension / (tr.efficiency * tr.ratio)
        m = self.params.escon["substeps"]
        w, theta = self.motor_speed.copy(), self.motor_angle.copy()
        self.escon.step_with_motors(command.enabled, command.mode, command.setpoint, theta, w, dt / m, m, tr, load)
        self.motor_angle, self.motor_speed = theta, w
        s1 = self.spool_position
        d = usrt.plant_step_into(self.model, self._data, self.q, self.qd, float(dt), spool_position=s0,
                                 spool_velocity=(s1 - s0) / dt)
        self.q, self.qd = d.q.copy(), d.qd.copy()     # the state stays the plant's own (readings hold it)

    def _stopped(self, q0, qd0, qdd) -> None:
        # the cable tensions stay the plant's; the wrench is that of the motion that happened
        self.qdd = qdd
        self.wrench = base_wrench_kernel(self.model.packed, q0, qd0, qdd)

    def readings(self, stamp: float) -> RawReadings:
        p, e = self.usrt_sensor_params, self.params.usrt
        frame = usrt_sensors.sensor_frame(self.model, self.geometry, p, self.q, self.qd, stamp, 0, self.rng)
        return RawReadings(absolute_counts=None, distances=quantize(frame.distances, e["distance_resolution"]),
                           gyros=quantize(frame.gyros, e["gyro_resolution"]), **self._analog(stamp))


def emulated_tail(tail: str, seed: int = 0, params: EmulatorParameters | None = None, model=None,
                  tr: Transmission | None = None) -> EmulatedTail:
    """The emulated drivers, motors and tail of ``tail`` with the default parameter files.

    ``seed`` seeds every noise source, so two emulators with one seed produce the same samples.
    """
    from tail_control.config import load_sensor_parameters

    from ..transmission import load_transmission
    from .params import load_emulator_parameters

    params = load_emulator_parameters() if params is None else params
    r3rt_sensor_params, usrt_sensor_params = load_sensor_parameters()
    rng = np.random.default_rng(seed)
    if tail == "r3rt":
        model = r3rt.load_r3rt() if model is None else model
        tr = load_transmission("r3rt", model=model) if tr is None else tr
        return R3rtTail(model, tr, r3rt_sensor_params, params, rng)
    if tail == "usrt":
        model = usrt.load_usrt() if model is None else model
        tr = load_transmission("usrt") if tr is None else tr
        return UsrtTail(model, tr, r3rt_sensor_params, params, rng, usrt_sensor_params)
    raise ValueError(f"emulated_tail: unknown tail '{tail}' (expected 'r3rt' or 'usrt')")
