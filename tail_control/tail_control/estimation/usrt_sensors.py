"""USRT joint sensing (dissertation section 7.1.2): displacement-sensor kinematics and gyro rates.

Geometry (Fig. 7.1, Eqs. 7.5-7.7).  Joint j carries two sensors, m = 1, 2,
mounted at radius r_sn along the axes of the sensor frame j-1,S, which is the
disk frame turned by -45 deg about z: m = 1 along x_S, m = 2 along y_S (this is
the assignment under which Eq. 7.10 is sensor 1 and Eq. 7.11, a function of
gamma_j alone, is sensor 2; Eq. 7.6 lists the axes the other way round).  The
constraints of Eq. 7.5 put the sensor base in the plane of the joint centre
and the tip at the same in-plane offset, L_sn further along the link axis:

    base relative to joint j  = s_j r_sn e_m          (frame j-1),
    tip relative to joint j   = s_j r_sn e_m + L_sn z  (frame j),   s_j = (-1)^j,

so the zero-angle length is L_sn (the offset b of Eq. 7.16) and the base-to-
joint vector of Eq. 7.1 is p_SJ = -s_j r_sn e_m.  (Eq. 7.6 prints p_SJ with
the opposite sign; taken literally the zero-angle length would be
sqrt(4 r_sn^2 + L_sn^2) and Eqs. 7.10-7.11 would not follow.)

Functions here are vectorised over joints / workspace samples.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import UsrtSensorParameters

N_JOINTS = 6
_C45 = np.sqrt(0.5)
# Sensor axes e_m in the disk frame: R_Z(-45 deg) x and R_Z(-45 deg) y (Fig. 7.1).
SENSOR_AXES = np.array([[_C45, -_C45, 0.0], [_C45, _C45, 0.0]])
_MASK_Y = np.outer([1.0, 0.0, 1.0], [1.0, 0.0, 1.0])
_MASK_X = np.outer([0.0, 1.0, 1.0], [0.0, 1.0, 1.0])


def rot_x(a):
    """R_X(a), stacked over the shape of ``a``."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(a):
    """R_Y(a), stacked over the shape of ``a``."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    """R_Z(a), stacked over the shape of ``a``."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def joint_rotation(phi, theta):
    """R_(j-1)j = R_Y(phi) R_X(theta) (Eq. 6.43)."""
    return rot_y(phi) @ rot_x(theta)


def joint_side(j):
    """s_j = (-1)^j: sensors alternate above/below the universal joint (Eqs. 7.6-7.7)."""
    return np.where(np.asarray(j) % 2 == 0, 1.0, -1.0)


def joint_bend(phi, theta):
    """beta_j = acos(z . R_Y(phi) R_X(theta) z) = acos(cos phi cos theta) (Eq. 6.51)."""
    return np.arccos(np.clip(np.cos(phi) * np.cos(theta), -1.0, 1.0))


@dataclass(frozen=True)
class UsrtSensorGeometry:
    """Displacement-sensor geometry and its linear embedded calibration (Eqs. 7.6-7.7, 7.16-7.17).

    radius r_sn, length L_sn [m]; beta_lim [rad] the joint workspace (Table 6.2);
    margin [rad] the bend beyond beta_lim still accepted as a real reading;
    k_phi, k_theta [m/rad] the fitted coefficients K_phi, K_theta for a joint with
    s_j = +1 (for s_j = -1 they change sign, see :func:`linear_coefficients`).
    """

    radius: float
    length: float
    beta_lim: float
    margin: float
    k_phi: float
    k_theta: float


def _mounts(radius, length, side):
    """(p_SJ in frame j-1, p_JS in frame j) for m = 1, 2, shape (..., 2, 3) (Eqs. 7.1-7.2 under Eq. 7.5)."""
    side = np.asarray(side, dtype=float)[..., None, None]
    base = side * radius * SENSOR_AXES
    return -base, base + length * np.array([0.0, 0.0, 1.0])


def sensor_vectors(radius, length, phi, theta, side):
    """p_j,m,sn in frame j-1 (Eq. 7.3), shape (..., 2, 3)."""
    p_sj, p_js = _mounts(radius, length, side)
    rot = joint_rotation(phi, theta)
    return p_sj + np.einsum("...ab,...mb->...ma", rot, p_js)


def distances_from_angles(radius, length, phi, theta, side):
    """d_j,m,sn = ||p_j,m,sn|| (Eqs. 7.3-7.4), shape (..., 2)."""
    return np.linalg.norm(sensor_vectors(radius, length, phi, theta, side), axis=-1)


def sensor_distances(geometry: UsrtSensorGeometry, q) -> np.ndarray:
    """The 12 distances of a frame for the state q = (phi_1..6, theta_1..6), joint-major order."""
    q = np.asarray(q, dtype=float)
    j = np.arange(1, N_JOINTS + 1)
    return distances_from_angles(geometry.radius, geometry.length, q[:6], q[6:], joint_side(j)).reshape(12)


def _solve_offset_angle(c, radius, arm):
    """x in (-90, 90) deg with -2 r^2 cos x + 2 r a sin x = c; NaN where no solution.

    The left side is 2 r sqrt(r^2 + a^2) sin(x - delta), delta = atan2(r, a).
    """
    amp = 2 * radius * np.sqrt(radius**2 + arm**2)
    ratio = c / amp
    x = np.arctan2(radius, arm) + np.arcsin(np.clip(ratio, -1.0, 1.0))
    ok = (np.abs(ratio) <= 1.0) & (np.abs(x) < np.pi / 2)
    return np.where(ok, x, np.nan)


def angles_analytic(radius, length, d1, d2, side):
    """(phi_j, theta_j) from the two distances, analytic inverse of Eqs. 7.5-7.12.

    gamma_j from Eq. 7.11 (sensor 2), rho_j from Eq. 7.10 (sensor 1) given
    gamma_j, both in (-90, 90) deg; then the joint z-axis of Eq. 7.12 gives
    theta_j = -asin(v_y), phi_j = atan2(v_x, v_z).  NaN where the distances
    admit no solution.  The sensor-frame rotation R_Y(rho) R_X(gamma) of Eq. 7.8
    matches the joint's z-axis but not its (second-order) twist, so this is
    exact only to second order in the angles; see :func:`angles_exact`.
    """
    side = np.asarray(side, dtype=float)
    base = 2 * radius**2 + length**2
    gamma = side * _solve_offset_angle(np.asarray(d2) ** 2 - base, radius, length)
    rho = -side * _solve_offset_angle(np.asarray(d1) ** 2 - base, radius, length * np.cos(gamma))
    v_s = np.stack([np.cos(gamma) * np.sin(rho), -np.sin(gamma), np.cos(gamma) * np.cos(rho)], -1)
    v = v_s @ rot_z(-np.pi / 4).T
    theta = -np.arcsin(np.clip(v[..., 1], -1.0, 1.0))
    phi = np.arctan2(v[..., 0], v[..., 2])
    return phi, theta


def angles_exact(radius, length, d1, d2, side, iterations: int = 3):
    """(phi_j, theta_j) solving Eqs. 7.1-7.4 exactly: the analytic inverse refined by Newton steps.

    The Jacobian of d_m is p_m . (dR/dangle) p_JS,m / d_m.  NaN where the
    analytic start is NaN.
    """
    phi, theta = angles_analytic(radius, length, d1, d2, side)
    d_meas = np.stack([d1, d2], -1)
    p_sj, p_js = _mounts(radius, length, side)
    for _ in range(iterations):
        ry, rx = rot_y(phi), rot_x(theta)
        # d/da R_Y(a) = R_Y(a + pi/2) with the y row/column zeroed; likewise for R_X.
        dry = rot_y(phi + np.pi / 2) * _MASK_Y
        drx = rot_x(theta + np.pi / 2) * _MASK_X
        tip = np.einsum("...ab,...mb->...ma", ry @ rx, p_js)
        p = p_sj + tip
        d = np.linalg.norm(p, axis=-1)
        jac_phi = np.einsum("...ma,...ab,...mb->...m", p, dry @ rx, p_js) / d
        jac_theta = np.einsum("...ma,...ab,...mb->...m", p, ry @ drx, p_js) / d
        r = d_meas - d
        det = jac_phi[..., 0] * jac_theta[..., 1] - jac_phi[..., 1] * jac_theta[..., 0]
        phi = phi + (jac_theta[..., 1] * r[..., 0] - jac_theta[..., 0] * r[..., 1]) / det
        theta = theta + (jac_phi[..., 0] * r[..., 1] - jac_phi[..., 1] * r[..., 0]) / det
    return phi, theta


def linear_coefficients(geometry: UsrtSensorGeometry, side):
    """(K_phi, K_theta) of Eq. 7.17 for joints of the given side s_j (the fit is for s_j = +1; odd)."""
    side = np.asarray(side, dtype=float)
    return side * geometry.k_phi, side * geometry.k_theta


def angles_linear(geometry: UsrtSensorGeometry, d1, d2, side):
    """(phi_j, theta_j) from the embedded linear form, Eq. 7.17."""
    k_phi, k_theta = linear_coefficients(geometry, side)
    d1, d2 = np.asarray(d1), np.asarray(d2)
    return (d1 + d2 - 2 * geometry.length) / (2 * k_phi), (d1 - d2) / (2 * k_theta)


def workspace_grid(beta_lim: float, step: float):
    """Equally spaced (phi, theta) pairs with joint bend beta_j <= beta_lim (the joint workspace)."""
    axis = np.arange(-beta_lim, beta_lim + 0.5 * step, step)
    phi, theta = np.meshgrid(axis, axis, indexing="ij")
    inside = joint_bend(phi, theta) <= beta_lim + 1e-12
    return phi[inside], theta[inside]


def fit_linear_coefficients(radius, length, beta_lim, step=np.radians(0.5)):
    """K_phi, K_theta of Eq. 7.16 by the three-stage regression of section 7.1.2 (s_j = +1).

    1. b = L_sn (zero-angle length).  2. A_11, A_21: least squares through the
    origin of d_m - L_sn on phi over phi in [-beta_lim, beta_lim], theta = 0.
    3. A_12, A_22: least squares of the remaining d_m - L_sn - A_m1 phi on theta
    over the equally spaced workspace grid.  Returns a dict with the four
    coefficients and K_phi = (A_11 + A_21)/2, K_theta = (A_12 - A_22)/2.
    """
    phi = np.arange(-beta_lim, beta_lim + 0.5 * step, step)
    d = distances_from_angles(radius, length, phi, np.zeros_like(phi), 1.0) - length
    a_phi = phi @ d / (phi @ phi)
    gp, gt = workspace_grid(beta_lim, step)
    rest = distances_from_angles(radius, length, gp, gt, 1.0) - length - gp[:, None] * a_phi
    a_theta = gt @ rest / (gt @ gt)
    return {"A11": a_phi[0], "A21": a_phi[1], "A12": a_theta[0], "A22": a_theta[1],
            "k_phi": 0.5 * (a_phi[0] + a_phi[1]), "k_theta": 0.5 * (a_theta[0] - a_theta[1])}


def sensor_geometry(params: UsrtSensorParameters, beta_lim: float) -> UsrtSensorGeometry:
    """Geometry from the sensor parameters and the joint limit beta_lim, with K_phi, K_theta fitted."""
    fit = fit_linear_coefficients(params.sensor_radius, params.sensor_length, beta_lim)
    return UsrtSensorGeometry(params.sensor_radius, params.sensor_length, beta_lim,
                              params.workspace_margin, float(fit["k_phi"]), float(fit["k_theta"]))


def relative_angular_velocity(phi, gyro_prev, gyro_next, theta):
    """omega_(j-1)j in frame j-1 = R_(j-1)j omega_j^j - omega_(j-1)^(j-1) (Eq. 7.13)."""
    rot = joint_rotation(phi, theta)
    return np.einsum("...ab,...b->...a", rot, gyro_next) - gyro_prev


def joint_rates_full(phi, theta, gyro_prev, gyro_next):
    """(phi_dot_j, theta_dot_j) = (rho_j . omega_rel, gamma_j . omega_rel) (Eqs. 7.13-7.15).

    In frame j-1, rho_j = y (Eq. 6.45) and gamma_j = R_(j-1)j x = R_Y(phi) x (Eq. 6.46).
    """
    w = relative_angular_velocity(phi, gyro_prev, gyro_next, theta)
    gamma = np.stack([np.cos(phi), np.zeros_like(phi), -np.sin(phi)], -1)
    return w[..., 1], np.einsum("...a,...a->...", gamma, w)


def joint_rates_simplified(phi, theta, gyro_prev, gyro_next):
    """(phi_dot_j, theta_dot_j) from the component form of Eq. 7.20."""
    phi_dot = gyro_next[..., 1] * np.cos(theta) - gyro_prev[..., 1] - gyro_next[..., 2] * np.sin(theta)
    theta_dot = gyro_next[..., 0] - gyro_prev[..., 0] * np.cos(phi) + gyro_prev[..., 2] * np.sin(phi)
    return phi_dot, theta_dot


def linearization_error_map(geometry: UsrtSensorGeometry, step=np.radians(0.5)) -> dict:
    """Analytic vs linear joint angles over the joint workspace (the content of Fig. 7.2).

    For every workspace sample (phi, theta) the exact distances (Eqs. 7.1-7.4)
    are inverted analytically (Eqs. 7.5-7.12) and linearly (Eq. 7.17).  Returns
    arrays of the samples and errors (linear - analytic, and each vs the true
    angles) for a joint with s_j = +1.
    """
    phi, theta = workspace_grid(geometry.beta_lim, step)
    d = distances_from_angles(geometry.radius, geometry.length, phi, theta, 1.0)
    pa, ta = angles_analytic(geometry.radius, geometry.length, d[:, 0], d[:, 1], 1.0)
    pl, tl = angles_linear(geometry, d[:, 0], d[:, 1], 1.0)
    return {"phi": phi, "theta": theta, "beta": joint_bend(phi, theta),
            "phi_linear_error": pl - pa, "theta_linear_error": tl - ta,
            "phi_analytic_vs_true": pa - phi, "theta_analytic_vs_true": ta - theta,
            "phi_linear_vs_true": pl - phi, "theta_linear_vs_true": tl - theta}


def link_gyro_rates(model, q, qd, base_rate=(0.0, 0.0, 0.0)) -> np.ndarray:
    """True gyro readings (7, 3): omega_i^i = R_i^T omega_i for links 0..6 [rad/s].

    omega_i = omega_0 + sum_{j<=i} (phi_dot_j rho_j + theta_dot_j gamma_j) in the
    tail frame (Eqs. 6.49-6.50 unrolled), with the joint axes and link
    orientations from the USRT model's ``link_kinematics``; ``base_rate`` is
    omega_0 (zero on a fixed mount).
    """
    from tail_dynamics.usrt import link_kinematics

    kin = link_kinematics(model, q)
    qd = np.asarray(qd, dtype=float)
    steps = qd[:N_JOINTS, None] * kin.rho + qd[N_JOINTS:, None] * kin.gamma
    omega = np.asarray(base_rate, dtype=float) + np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
    return np.einsum("iba,ib->ia", kin.R, omega)


def sensor_frame(model, geometry: UsrtSensorGeometry, params: UsrtSensorParameters, q, qd,
                 stamp: float, sequence: int, rng: np.random.Generator | None = None):
    """The frame the MCU would send for the true state: exact distances (Eqs. 7.1-7.4) and gyro rates,
    with Gaussian noise of std ``distance_noise`` / ``gyro_noise`` when ``rng`` is given."""
    from .frames import UsrtSensorFrame

    d = sensor_distances(geometry, q)
    w = link_gyro_rates(model, q, qd)
    if rng is not None:
        d = d + rng.normal(0.0, params.distance_noise, d.shape)
        w = w + rng.normal(0.0, params.gyro_noise, w.shape)
    return UsrtSensorFrame(float(stamp), int(sequence), d, w)
