"""Tail loading sources for the legged plant (section 8.1.4's six inputs).

Each source has ``step(t, dt) -> (F_T, M_T)``: the base wrench of the tail over the plant
step starting at t, in the tail frame T about its origin, in the tail models' sign
convention (the load the mount applies *to the tail*; the tail loads the robot with
-F_T, -M_T; tail_dynamics docs, Eqs. 6.33-6.35 and 6.89-6.91), and ``reference`` (F, M):
the static wrench of the configuration the robot's rigid-body tail proxy stands for.  The
plant applies -(W - W_ref) at the mount, so the proxy carries the tail's weight and
inertia and the source adds what the tail's motion changes.

* :class:`R3rtTail`: Eq. 6.4 with ``forward_dynamics_and_base_wrench_into`` (fast path, one data
  object), semi-implicit Euler at the plant rate (or the tail_plant node's RK4,
  ``integrator="rk4"``), the inner loop (R3rtController, Eq. 7.34) at its own period.
* :class:`UsrtTail`: the USRT cable plant (``plant_step_into``, tensions checked as
  ``plant_step`` does) with UsrtController, wrench of Eqs. 6.89-6.91 at the step's mean acceleration
  (``base_wrench_into``, in the same data object).
* :class:`RecordedWrench`: a recorded time series (hardware in the loop: arrays, a CSV or a
  rosbag2 MCAP bag of /tail/base_wrench), interpolated linearly.
"""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from tail_control.closed_loop import R3rtPlant, Sensing
from tail_control.control.common import Reference
from tail_control.estimation.estimate import EstimateFlag, StateEstimate

from tail_dynamics import r3rt, usrt


def _true_estimate(t, q, qd, ok) -> StateEstimate:
    return StateEstimate(t, q.copy(), qd.copy(), ok, ok, EstimateFlag.NONE)


class _ControlledTail:
    """Shared bookkeeping: zero-order-hold control at ``control_period`` on the true state, or through
    ``sensing`` (:class:`tail_control.closed_loop.Sensing`): as the graph's tail_plant and state_estimator,
    every plant step k at t measures a sensor frame (stamp t, sequence k) of the true state and estimates
    from it (``estimate``: the latest estimate); the controller acts on the estimate of its step."""

    n: int

    def __init__(self, model, controller, reference: Callable[[float], Reference], q0, q_ref=None,
                 control_period: float = 0.002, sensing: Sensing | None = None):
        self.model = model
        self.controller = controller
        self.reference_fn = reference
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros(self.n)
        self.qdd = np.zeros(self.n)
        self.u = None
        self.control_period = control_period
        self._next_control = 0.0
        self._ok = np.ones(self.n, dtype=bool)
        self._data = model.create_data()     # working memory of the model's fast path (*_into)
        self.status = 0
        self.reference = self.static_wrench(self.q if q_ref is None else np.asarray(q_ref, dtype=float))
        self.sensing = sensing
        self.estimate = None
        self._frames = 0

    def _control(self, t: float) -> None:
        if self.sensing is not None:
            self.estimate = self.sensing.estimate(self.sensing.measure(t, self._frames, self.q, self.qd))
            self._frames += 1
        if self.u is None or t >= self._next_control - 1e-12:
            est = _true_estimate(t, self.q, self.qd, self._ok) if self.sensing is None else self.estimate
            out = self.controller.step(est, self.reference_fn(t))
            self.u, self.status = out.u, out.status
            self._next_control = t + self.control_period


class R3rtTail(_ControlledTail):
    """R3RT plant + R3rtController; q = [phi, beta_1, beta_2].

    ``integrator``: "euler" (semi-implicit, the studies') or "rk4" (classical RK4 of Eq. 6.4 under the
    held input, :class:`tail_control.closed_loop.R3rtPlant`: the tail_plant node's); the wrench is the
    forward dynamics' at the step's start either way (Eqs. 6.33-6.35)."""

    n = 3

    def __init__(self, *args, integrator: str = "euler", **kwargs):
        super().__init__(*args, **kwargs)
        if integrator not in ("euler", "rk4"):
            raise ValueError(f"R3rtTail: integrator must be 'euler' or 'rk4', got {integrator!r}")
        self._rk4 = R3rtPlant(self.model, self.q) if integrator == "rk4" else None

    def static_wrench(self, q):
        return r3rt.static_base_wrench(self.model, q)

    def step(self, t: float, dt: float):
        self._control(t)
        data = r3rt.forward_dynamics_and_base_wrench_into(self.model, self._data, self.q, self.qd,
                                                          np.ascontiguousarray(self.u, dtype=float))
        self.qdd = data.qdd.copy()
        if self._rk4 is None:
            self.qd = self.qd + dt * self.qdd
            self.q = self.q + dt * self.qd
        else:
            self._rk4.q, self._rk4.qd = self.q, self.qd
            self._rk4.step(self.u, dt)
            self.q, self.qd = self._rk4.q, self._rk4.qd
        if not (np.isfinite(self.q).all() and np.isfinite(self.qd).all()):
            raise ValueError(f"R3rtTail: the state left the finite numbers (q = {self.q})")
        return data.F_T.copy(), data.M_T.copy()


class UsrtTail(_ControlledTail):
    """USRT cable plant + UsrtController; q = [phi_1..6, theta_1..6]."""

    n = 12

    def static_wrench(self, q):
        z = np.zeros(12)
        return self._tail_frame(usrt.base_wrench(self.model, q, z, z))

    @staticmethod
    def _tail_frame(w_lc):
        return usrt.R_LC_T.T @ w_lc[:3], usrt.R_LC_T.T @ w_lc[3:]

    def step(self, t: float, dt: float):
        self._control(t)
        q0, qd0 = self.q, self.qd
        data = usrt.plant_step_into(self.model, self._data, q0, qd0, float(dt),
                                    tensions=usrt.check_tensions(self.u, "UsrtTail.step"))
        self.qdd = (data.qd - qd0) / dt
        self.q, self.qd = data.q.copy(), data.qd.copy()
        return self._tail_frame(usrt.base_wrench_into(self.model, data, q0, qd0, self.qdd))


class RecordedWrench:
    """A tail wrench time series (e.g. from the load cell of the emulated or real hardware).

    t: (n,) [s]; wrench: (n, 6) [F_T; M_T] in the tail frame, tail-model sign convention.
    ``reference`` defaults to the first sample (the tail at rest in the proxy's configuration).
    """

    def __init__(self, t, wrench, reference=None):
        self.t = np.asarray(t, dtype=float)
        self.wrench = np.asarray(wrench, dtype=float)
        if self.t.ndim != 1 or self.wrench.shape != (self.t.size, 6) or self.t.size < 2:
            raise ValueError(f"RecordedWrench: need t (n,) and wrench (n, 6) with n >= 2, "
                             f"got {self.t.shape} and {self.wrench.shape}")
        if not (np.all(np.diff(self.t) > 0) and np.all(np.isfinite(self.wrench))):
            raise ValueError("RecordedWrench: t must increase strictly and the wrench be finite")
        w0 = self.wrench[0] if reference is None else np.asarray(reference, dtype=float)
        self.reference = (w0[:3], w0[3:])

    @classmethod
    def from_csv(cls, path: str | Path):
        """Columns t, Fx, Fy, Fz, Mx, My, Mz (header row), as the studies write them."""
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.shape[1] < 7:
            raise ValueError(f"RecordedWrench: {path} needs 7 columns t,Fx,Fy,Fz,Mx,My,Mz, got {data.shape[1]}")
        return cls(data[:, 0], data[:, 1:7])

    @classmethod
    def from_bag(cls, folder: str | Path, topic: str = "/tail/base_wrench", reference=None):
        """The WrenchStamped messages of ``topic`` in a rosbag2 MCAP bag (tail_drivers.recorder):
        time from the header stamps, relative to the first; the messages carry the tail's load on
        its base, so the tail-model sign is their negative (tail_control.converters)."""
        from tail_drivers.recorder.bag import read_bag
        t, w = [], []
        for _, _, _, msg in read_bag(folder, topics=[topic]):
            s = msg.header.stamp
            t.append(s.sec + 1e-9 * s.nanosec)
            f, m = msg.wrench.force, msg.wrench.torque
            w.append([-f.x, -f.y, -f.z, -m.x, -m.y, -m.z])
        if not t:
            raise ValueError(f"RecordedWrench: bag {folder} has no messages on {topic}")
        return cls(np.asarray(t) - t[0], np.asarray(w), reference)

    def step(self, t: float, dt: float):
        w = np.array([np.interp(t, self.t, self.wrench[:, k]) for k in range(6)])
        return w[:3], w[3:]


class HeldWrench:
    """The latest tail wrench received (live /tail/base_wrench: emulated or real hardware),
    held until the next one.  ``reference``: the static wrench of the proxy's configuration."""

    def __init__(self, reference):
        w0 = np.asarray(reference, dtype=float).reshape(6)
        self.reference = (w0[:3], w0[3:])
        self.wrench = w0.copy()

    def set(self, wrench) -> None:
        w = np.asarray(wrench, dtype=float).reshape(6)
        if not np.all(np.isfinite(w)):
            raise ValueError(f"HeldWrench: wrench must be finite, got {w}")
        self.wrench = w

    def step(self, t: float, dt: float):
        return self.wrench[:3], self.wrench[3:]
