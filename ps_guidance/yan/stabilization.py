"""The pseudospectral LQ control law (Yan 2006, Secs. 2.2 and 3.4.4–3.4.6) against the Riccati solution, and
receding-horizon magnetic stabilisation in an eccentric orbit.

PS law (Eqs. 2.56–2.80 / 3.112–3.137, h = (t_f − t_0)/2 per erratum E1): collocate state and costate of the
LQ two-point boundary-value problem on N LGL points, impose a_0 = x0 and the receding-horizon terminal
conditions a_N = 0, c_N = 0 (Kwon & Pearson), and solve the overdetermined n(2N+2)… system in the least-squares
sense: b_0 = K x0 + k_f (feedback + forced response). No integration.

Riccati: Ṗ = −(PA + AᵀP − P G R⁻¹ Gᵀ P + Q), P(t_f) = P_f, integrated backward (scipy, rtol 1e-10); the gain
at t0 is −R⁻¹ Gᵀ P(t0). Yan's route also stores P and integrates the states forward (``riccati_route``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ps_guidance.lgl import differentiation_matrix, lgl_nodes
from ps_guidance.problems.yan import magnetic_stabilization as mst


def ps_law(A, G, forcing, Q, R, h, D):
    """(K (m, n), k_f (m,)): b_0 = K a_0 + k_f from the collocated TPBVP. A (N, n, n), G (N, n, m),
    forcing (N, n) at the nodes; h = horizon/2; D the LGL differentiation matrix."""
    N, n, _ = A.shape
    m = G.shape[2]
    Rinv = np.linalg.inv(R)
    F = -np.einsum("ij,kaj->kia", Rinv, G)                  # F_k = −R⁻¹G_kᵀ  (N, m, n)
    GF = np.einsum("kia,kaj->kij", G, F)                    # G_k F_k          (N, n, n)
    DI = np.kron(D, np.eye(n))
    Am = DI.copy()
    Ap = DI.copy()
    Gt = np.zeros_like(DI)
    Qt = np.zeros_like(DI)
    for k in range(N):
        s = slice(n * k, n * k + n)
        Am[s, s] -= h * A[k]
        Ap[s, s] += h * A[k].T
        Gt[s, s] = GF[k]
        Qt[s, s] = Q
    P1 = np.zeros((2 * n, n * N)); P1[:n, n * (N - 1):] = np.eye(n)     # a_N = 0
    P2 = np.zeros((2 * n, n * N)); P2[n:, n * (N - 1):] = np.eye(n)     # c_N = 0
    V = np.vstack([np.hstack([Am, -h * Gt]), np.hstack([h * Qt, Ap]), np.hstack([P1, P2])])
    Vw = np.concatenate([h * forcing.reshape(-1), np.zeros(n * N), np.zeros(2 * n)])
    V0, Vd = V[:, :n], V[:, n:]
    rhs = np.hstack([-V0, Vw[:, None]])
    solution = np.linalg.lstsq(Vd, rhs, rcond=None)[0]     # [W | W_v V_w]  (Eq. 3.133)
    c0 = solution[n * (N - 1):n * (N - 1) + n]              # costate at node 0 (after a_1..a_N)
    K = F[0] @ c0[:, :n]
    k_f = F[0] @ c0[:, n]
    return K, k_f


def ps_gain(orbit, inertia, t0, horizon, points=30, Q=None, R=None, feedforward=True):
    """PS law at t0 over [t0, t0 + horizon] on ``points`` LGL points (the model of magnetic_stabilization)."""
    Q = np.eye(6) if Q is None else Q
    R = np.eye(3) if R is None else R
    tau = lgl_nodes(points)
    h = 0.5 * horizon
    t = t0 + h * (tau + 1.0)
    A, G, Fd = mst.linear_model(orbit, inertia, t)
    forcing = Fd.copy()
    if feedforward:
        m_bar = mst.feedforward_dipole(orbit, inertia, t)
        forcing = Fd - np.einsum("kij,kj->ki", G, m_bar)
    K, k_f = ps_law(A, G, forcing, Q, R, h, differentiation_matrix(points))
    return K, k_f


def riccati_gain(orbit, inertia, t0, horizon, Q=None, R=None, P_final=None, rtol=1e-10):
    """Riccati gain −R⁻¹GᵀP(t0), P(t0 + horizon) = P_f, integrated backward."""
    Q = np.eye(6) if Q is None else Q
    R = np.eye(3) if R is None else R
    P_final = np.eye(6) if P_final is None else P_final
    Rinv = np.linalg.inv(R)

    def rhs(t, p):
        P = p.reshape(6, 6)
        A, G, _ = mst.linear_model(orbit, inertia, t)
        A, G = A[0], G[0]
        return -(P @ A + A.T @ P - P @ G @ Rinv @ G.T @ P + Q).reshape(-1)

    sol = solve_ivp(rhs, (t0 + horizon, t0), P_final.reshape(-1), rtol=rtol, atol=1e-12, method="DOP853",
                    dense_output=True)
    P0 = sol.y[:, -1].reshape(6, 6)
    _, G, _ = mst.linear_model(orbit, inertia, t0)
    return -Rinv @ G[0].T @ P0, sol


def riccati_route(orbit, inertia, x0, t0, horizon, samples=200):
    """Yan's three steps: integrate P backward, store it, integrate the closed-loop states forward."""
    K0, sol = riccati_gain(orbit, inertia, t0, horizon)

    def closed_loop(t, x):
        A, G, _ = mst.linear_model(orbit, inertia, t)
        P = sol.sol(t).reshape(6, 6)
        return (A[0] - G[0] @ G[0].T @ P) @ x

    forward = solve_ivp(closed_loop, (t0, t0 + horizon), x0, rtol=1e-10, atol=1e-12, method="DOP853",
                        t_eval=np.linspace(t0, t0 + horizon, samples))
    return K0, forward


def compare_laws(case: int = 1, points: int = 30, repeats: int = 3) -> dict:
    """Sec. 3.4.6.1 / Fig. 3.16: circular 560-km orbit, one-orbit horizon, t0 = 0, Q = R = P_f = I."""
    orbit = mst.Orbit(mst.magnetic.R_EARTH + mst.PERIGEE_ALTITUDE, 0.0)
    inertia = mst.INERTIA_CASES[case]
    T = orbit.period
    ps_times, ric_times, route_times = [], [], []
    for _ in range(repeats):
        c = time.process_time(); K_ps, _ = ps_gain(orbit, inertia, 0.0, T, points, feedforward=False)
        ps_times.append(time.process_time() - c)
        c = time.process_time(); K_ric, _ = riccati_gain(orbit, inertia, 0.0, T); ric_times.append(time.process_time() - c)
        x0 = np.radians([30, 30, 30, 0.03, 0.03, 0.03])
        c = time.process_time(); riccati_route(orbit, inertia, x0, 0.0, T); route_times.append(time.process_time() - c)
    row_scale = np.max(np.abs(K_ric), axis=1, keepdims=True)
    return {"case": case, "points": points, "max_relative_gain_difference": float(np.max(np.abs(K_ps - K_ric) / row_scale)),
            "ps_gain_row1": [float(v) for v in K_ps[0]], "riccati_gain_row1": [float(v) for v in K_ric[0]],
            "ps_law_cpu_median_s": float(np.median(ps_times)), "riccati_gain_cpu_median_s": float(np.median(ric_times)),
            "riccati_route_cpu_median_s": float(np.median(route_times)),
            "speed_ratio_riccati_gain_over_ps": float(np.median(ric_times) / np.median(ps_times)),
            "speed_ratio_riccati_route_over_ps": float(np.median(route_times) / np.median(ps_times))}


# ---- nonlinear plant (Eqs. 3.49–3.55) ------------------------------------------------------------------
def _dcm_321(phi, theta, psi):
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([[ct * cp, ct * sp, -st],
                     [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
                     [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])


def plant_rate(t, y, dipole, orbit, inertia):
    """y = [φ, θ, ψ, ω1, ω2, ω3] (Euler angles w.r.t. the orbit frame, inertial body rates)."""
    phi, theta, psi = y[:3]
    w = y[3:]
    I = np.asarray(inertia)
    radius, f, w0, _ = orbit.at(t)
    R_bo = _dcm_321(phi, theta, psi)
    p, q, r = w + w0 * R_bo[:, 1]                          # ω_B/O = ω − R_bo (0, −ω0, 0)ᵀ
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    angle_rates = [p + (q * sf + r * cf) * math.tan(theta), q * cf - r * sf, (q * sf + r * cf) / ct]
    nadir = R_bo[:, 2]
    torque_gg = 3.0 * magnetic_mu() / radius ** 3 * np.cross(nadir, I * nadir)
    b_body = R_bo @ mst.orbit_field(radius, f)
    torque_m = np.cross(dipole, b_body)
    wdot = (torque_gg + torque_m - np.cross(w, I * w)) / I
    return np.concatenate([angle_rates, wdot])


def magnetic_mu():
    return mst.magnetic.MU_EARTH


def libration_state(t, y, orbit):
    """δX = [φ, θ, ψ, φ̇, θ̇, ψ̇] of the linear model from the plant state."""
    rates = plant_rate(t, y, np.zeros(3), orbit, (1.0, 1.0, 1.0))[:3]
    return np.concatenate([y[:3], rates])


@dataclass
class StabilizationRun:
    times: np.ndarray
    euler_deg: np.ndarray        # (k, 3) roll, pitch, yaw at the update times
    dipole: np.ndarray           # (k, 3) applied, A m²
    law_cpu_s: np.ndarray
    figures: dict


def fly_stabilization(case: int = 2, samples: int = 1000, period_s: float = 50.0, points: int = 30,
                      feedforward: bool = True, eccentricity: float = mst.ECCENTRICITY,
                      initial_euler_deg=(0.0, 0.0, 0.0), step_s: float = 1.0) -> StabilizationRun:
    """Sec. 3.4.6.2: RHC with the PS law, one-orbit horizon, re-computed every ``period_s`` and held (ZOH,
    our choice), nonlinear plant with RK4, applied dipole m − m̄ clipped to ±30 A·m²."""
    orbit = mst.Orbit.perigee_altitude(mst.PERIGEE_ALTITUDE, eccentricity)
    inertia = mst.INERTIA_CASES[case]
    _, _, w0, _ = orbit.at(0.0)
    y = np.concatenate([np.radians(initial_euler_deg), [0.0, -float(w0), 0.0]])
    times, euler, dipoles, cpu = [], [], [], []
    t = 0.0
    steps = int(round(period_s / step_s))
    for _ in range(samples):
        x = libration_state(t, y, orbit)
        c = time.process_time()
        K, k_f = ps_gain(orbit, inertia, t, orbit.period, points, feedforward=feedforward)
        u = K @ x + k_f
        if feedforward:
            u = u - mst.feedforward_dipole(orbit, inertia, t)[0]
        cpu.append(time.process_time() - c)
        m = np.clip(u, -mst.MAX_DIPOLE, mst.MAX_DIPOLE)
        times.append(t); euler.append(np.degrees(y[:3])); dipoles.append(m)
        for _ in range(steps):
            k1 = plant_rate(t, y, m, orbit, inertia)
            k2 = plant_rate(t + step_s / 2, y + step_s / 2 * k1, m, orbit, inertia)
            k3 = plant_rate(t + step_s / 2, y + step_s / 2 * k2, m, orbit, inertia)
            k4 = plant_rate(t + step_s, y + step_s * k3, m, orbit, inertia)
            y = y + step_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += step_s
    times, euler, dipoles, cpu = map(np.array, (times, euler, dipoles, cpu))
    last = times >= times[-1] - orbit.period
    figures = {"case": case, "inertia": list(inertia), "eccentricity": eccentricity, "samples": samples,
               "period_s": period_s, "points": points, "feedforward": feedforward,
               "orbit_period_s": orbit.period, "duration_orbits": float(times[-1] / orbit.period),
               "max_abs_euler_last_orbit_deg": [float(v) for v in np.max(np.abs(euler[last]), axis=0)],
               "max_abs_dipole_last_orbit": float(np.max(np.abs(dipoles[last]))),
               "law_cpu_median_s": float(np.median(cpu))}
    return StabilizationRun(times, euler, dipoles, cpu, figures)


def disturbance_ratios() -> dict:
    """Eqs. 3.141–3.145: yaw and roll disturbance-acceleration ratios Case 1 / Case 2 (k3 = I2/I3, k1 = I2/I1)."""
    (a1, a2, a3), (b1, b2, b3) = mst.INERTIA_CASES[1], mst.INERTIA_CASES[2]
    return {"yaw": (a2 / a3) / (b2 / b3), "roll": (a2 / a1) / (b2 / b1)}


__all__ = ["ps_law", "ps_gain", "riccati_gain", "riccati_route", "compare_laws", "fly_stabilization",
           "disturbance_ratios", "plant_rate"]
