"""Three-axis magnetic stabilisation with a linear-quadratic law (Yan 2006, Sec. 3.4, Eqs. 3.49–3.137).

Linearised librations X = [φ, θ, ψ, φ̇, θ̇, ψ̇] (3-2-1 roll, pitch, yaw of the body w.r.t. the orbit frame) in a
possibly eccentric orbit (Eq. 3.58): Ẋ = A(t) X + G(t) m + F_d(t), with the A of Eq. 3.61 as reconstructed in
the note (the seed's matrix is garbled; σ1 = (I2 − I3)/I1, σ2 = (I3 − I1)/I2, σ3 = (I1 − I2)/I3), G of
Eq. 3.62 (m × B / I), and the eccentricity forcing F_d = (0, 0, 0, 0, ω̇0, 0), ω̇0 = −2 e (μ/R³) sin f.

Field: the non-rotating dipole in the orbit frame, Eq. 3.8, scaled by μ_f/R(t)³, with u = f (argument of
perigee 0), i_m = 35.4° and η_m = 0 — Yan gives neither i_m nor η_m for Sec. 3.4 (our assumption).

Table 3.2 reading (docs/yan.md): "semimajor axis 560 km" is read as a **perigee altitude of 560 km**
(a = 7709 km; a = R_E + 560 km would put the perigee 134 km below the surface at e = 0.1); the inertia row
"5.1, 5, 2" matches neither case, so the two cases of Sec. 3.4.6.2.2 are used: Case 1 (5, 5.1, 2), Case 2
(5.1, 2, 5) kg·m².

``setup()`` is the LQ problem of Sec. 3.4.6.1 as an LGL NLP (circular 560-km orbit, Case 1, 30° and
0.03 deg/s on every axis, one orbit, Q = R = P_f = I, SI units): IPOPT then solves what the Riccati
equation solves, a cross-check of both laws.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ps_guidance.ocp import Phase, Problem

from . import magnetic

NAME = "yan_magnetic_lq"
DESCRIPTION = "Yan (2006) 3.4.6.1: LQ magnetic stabilisation over one orbit (circular 560 km, Case 1, 30 deg)"
REFERENCE_VALUE = None          # Yan prints no cost; the test compares with the Riccati cost ½x0ᵀP(t0)x0
REFERENCE_UNITS = "-"
REFERENCE_SOURCE = "Yan (2006) Sec. 3.4.6.1 (Fig. 3.16: PS law agrees with the Riccati solution)"
REFERENCE_FIGURES = {
    "ps_law_cpu_s": (0.3, "Yan (2006) Sec. 3.4.6.1"),
    "riccati_cpu_s": (4.0, "Yan (2006) Sec. 3.4.6.1"),
    "case2_residual_deg": (1.0, "Yan (2006) Secs. 3.4.6.2.2, 3.4.7: residual librations within 1 deg at e = 0.1"),
    "yaw_disturbance_ratio": (6.375, "Yan (2006) Eqs. 3.141-3.145 (k3 = 2.55 vs 0.4)"),
    "roll_disturbance_ratio": (2.601, "Yan (2006) Eqs. 3.141-3.145"),
}

INERTIA_CASES = {1: (5.0, 5.1, 2.0), 2: (5.1, 2.0, 5.0)}     # kg m², Sec. 3.4.6.2.2
MAGNETIC_INCLINATION = math.radians(35.4)                  # i_m (assumed = orbit inclination)
MAGNETIC_PHASE = 0.0                                       # η_m (assumed)
PERIGEE_ALTITUDE = 560e3                                   # m, Table 3.2 read as perigee altitude
ECCENTRICITY = 0.1
MAX_DIPOLE = 30.0
STATE_NAMES = ("phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot")
STATE_UNITS = ("rad", "rad", "rad", "rad/s", "rad/s", "rad/s")
CONTROL_NAMES = ("dipole_x", "dipole_y", "dipole_z")


@dataclass(frozen=True)
class Orbit:
    """Kepler orbit, time from perigee passage (t = 0 at perigee; argument of perigee 0, so u = f)."""

    semimajor_axis: float
    eccentricity: float

    @classmethod
    def perigee_altitude(cls, altitude: float, eccentricity: float) -> "Orbit":
        return cls((magnetic.R_EARTH + altitude) / (1.0 - eccentricity), eccentricity)

    @property
    def mean_motion(self) -> float:
        return math.sqrt(magnetic.MU_EARTH / self.semimajor_axis ** 3)

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.mean_motion

    def at(self, t):
        """(radius, true anomaly f, ω0 = ḟ, ω̇0 = f̈) at time(s) t."""
        t = np.asarray(t, float)
        e = self.eccentricity
        M = self.mean_motion * t
        E = M.copy()
        for _ in range(30):                        # Newton on Kepler's equation (e ≤ 0.2 here)
            E = E - (E - e * np.sin(E) - M) / (1.0 - e * np.cos(E))
        radius = self.semimajor_axis * (1.0 - e * np.cos(E))
        f = 2.0 * np.arctan2(math.sqrt(1 + e) * np.sin(E / 2), math.sqrt(1 - e) * np.cos(E / 2))
        p = self.semimajor_axis * (1 - e * e)
        rate = math.sqrt(magnetic.MU_EARTH * p) / radius ** 2
        rate_dot = -2.0 * e * magnetic.MU_EARTH / radius ** 3 * np.sin(f)
        return radius, f, rate, rate_dot


def orbit_field(radius, f):
    """B in the orbit frame (T), Eq. 3.8 with μ_f/R³ and u = f (shape (3,) + shape(f))."""
    scale = magnetic.DIPOLE_STRENGTH / np.asarray(radius) ** 3
    u = np.asarray(f) - MAGNETIC_PHASE
    si, ci = math.sin(MAGNETIC_INCLINATION), math.cos(MAGNETIC_INCLINATION)
    return scale * np.array([np.cos(u) * si, -ci * np.ones_like(u), 2.0 * np.sin(u) * si])


def linear_model(orbit: Orbit, inertia, t):
    """A (k, 6, 6), G (k, 6, 3), F_d (k, 6) at times t (k,)."""
    t = np.atleast_1d(np.asarray(t, float))
    I1, I2, I3 = inertia
    s1, s2, s3 = (I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3
    radius, f, w0, w0dot = orbit.at(t)
    mu_r3 = magnetic.MU_EARTH / radius ** 3
    k = t.size
    A = np.zeros((k, 6, 6))
    A[:, 0, 3] = A[:, 1, 4] = A[:, 2, 5] = 1.0
    A[:, 3, 0] = -(3 * mu_r3 + w0 ** 2) * s1
    A[:, 3, 2] = w0dot
    A[:, 3, 5] = w0 * (1 - s1)
    A[:, 4, 1] = 3 * mu_r3 * s2
    A[:, 5, 0] = -w0dot
    A[:, 5, 2] = w0 ** 2 * s3
    A[:, 5, 3] = -w0 * (1 + s3)
    B1, B2, B3 = orbit_field(radius, f)
    G = np.zeros((k, 6, 3))
    G[:, 3, 1], G[:, 3, 2] = B3 / I1, -B2 / I1
    G[:, 4, 0], G[:, 4, 2] = -B3 / I2, B1 / I2
    G[:, 5, 0], G[:, 5, 1] = B2 / I3, -B1 / I3
    Fd = np.zeros((k, 6))
    Fd[:, 4] = w0dot
    return A, G, Fd


def feedforward_dipole(orbit: Orbit, inertia, t):
    """m̄ of Eqs. 3.77–3.79 (k, 3): the minimum-norm dipole ⟂ B whose pitch torque matches I2 ω̇0 = K sin f."""
    radius, f, _, w0dot = orbit.at(np.atleast_1d(t))
    B1, B2, B3 = orbit_field(radius, f)
    b2 = B1 ** 2 + B2 ** 2 + B3 ** 2
    K_sin_f = inertia[1] * w0dot
    return np.column_stack([-(B3 / b2) * K_sin_f, np.zeros_like(B1), (B1 / b2) * K_sin_f])


def setup(case: int = 1, horizon: float | None = None, initial_angle_deg: float = 30.0,
          initial_rate_deg_s: float = 0.03) -> Problem:
    """The Sec. 3.4.6.1 LQ problem (circular orbit) as an LGL NLP; the field is a polynomial-free function of
    t, so the dynamics are written with CasADi sin/cos of the orbit angle."""
    import casadi as ca

    orbit = Orbit(magnetic.R_EARTH + PERIGEE_ALTITUDE, 0.0)
    horizon = orbit.period if horizon is None else horizon
    inertia = INERTIA_CASES[case]
    I1, I2, I3 = inertia
    s1, s2, s3 = (I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3
    w0 = orbit.mean_motion
    scale_b = magnetic.DIPOLE_STRENGTH / orbit.semimajor_axis ** 3
    problem = Problem(NAME, sense="minimize", description=DESCRIPTION)
    phase = problem.add_phase(Phase("orbit", t0=0.0, tf=float(horizon), time_scale=horizon))
    a0, r0 = math.radians(initial_angle_deg), math.radians(initial_rate_deg_s)
    for name, units, value in zip(STATE_NAMES, STATE_UNITS, (a0, a0, a0, r0, r0, r0)):
        phase.add_state(name, units=units, initial=value, scale=a0 if units == "rad" else 1e-3, guess=(value, 0.0))
    for name in CONTROL_NAMES:
        phase.add_control(name, units="A*m^2", lower=-MAX_DIPOLE, upper=MAX_DIPOLE, scale=1.0, guess=0.0)
    si, ci = math.sin(MAGNETIC_INCLINATION), math.cos(MAGNETIC_INCLINATION)

    @phase.dynamics
    def librations(t, x, u, p):
        angle = w0 * t - MAGNETIC_PHASE
        B1, B2, B3 = scale_b * ca.cos(angle) * si, -scale_b * ci, 2 * scale_b * ca.sin(angle) * si
        m1, m2, m3 = u.dipole_x, u.dipole_y, u.dipole_z
        return {"phi": x.phi_dot, "theta": x.theta_dot, "psi": x.psi_dot,
                "phi_dot": -4 * w0 ** 2 * s1 * x.phi + w0 * (1 - s1) * x.psi_dot + (m2 * B3 - m3 * B2) / I1,
                "theta_dot": 3 * w0 ** 2 * s2 * x.theta + (m3 * B1 - m1 * B3) / I2,
                "psi_dot": w0 ** 2 * s3 * x.psi - w0 * (1 + s3) * x.phi_dot + (m1 * B2 - m2 * B1) / I3}

    phase.lagrange(lambda t, x, u, p: 0.5 * (sum(x[n] ** 2 for n in STATE_NAMES)
                                             + sum(u[n] ** 2 for n in CONTROL_NAMES)))
    problem.mayer(lambda ev: 0.5 * sum(ev.final[n] ** 2 for n in STATE_NAMES))
    return problem


__all__ = ["Orbit", "linear_model", "feedforward_dipole", "orbit_field", "setup", "INERTIA_CASES", "NAME",
           "DESCRIPTION"]
