"""Continuous–discrete extended Kalman filter (Crassidis & Junkins 2004, Table 5.9; Yan 2006 Ref. 51).

Model ẋ = f(x, u) + G w, w white with spectral density Q (E[w(t)w(s)ᵀ] = Q δ(t − s)); measurements
z_k = H x_k + v_k, v_k ~ N(0, R). Between measurements the state is propagated with RK4 and the
covariance with the first-order discrete form P ← Φ P Φᵀ + Q_d, Φ = I + F Δt + (F Δt)²/2,
Q_d = G Q Gᵀ Δt (Δt is the simulation step, small against the dynamics). F = ∂f/∂x comes from CasADi.
"""
from __future__ import annotations

import casadi as ca
import numpy as np


class ExtendedKalmanFilter:
    def __init__(self, dynamics: ca.Function, process_density: np.ndarray, measurement_covariance: np.ndarray,
                 x0: np.ndarray, p0: np.ndarray, measurement_matrix: np.ndarray | None = None):
        n = dynamics.size1_in(0)
        xs = ca.SX.sym("x", n)
        us = ca.SX.sym("u", dynamics.size1_in(1))
        fx = dynamics(xs, us)
        self._f = ca.Function("f", [xs, us], [fx])
        self._F = ca.Function("F", [xs, us], [ca.jacobian(fx, xs)])
        self.Q = np.asarray(process_density, float)
        self.R = np.asarray(measurement_covariance, float)
        self.H = np.eye(n) if measurement_matrix is None else np.asarray(measurement_matrix, float)
        self.x = np.asarray(x0, float).copy()
        self.P = np.asarray(p0, float).copy()
        self.n = n

    def _rate(self, x, u):
        return np.asarray(self._f(x, u)).ravel()

    def predict(self, u: np.ndarray, dt: float) -> None:
        x = self.x
        k1 = self._rate(x, u)
        k2 = self._rate(x + 0.5 * dt * k1, u)
        k3 = self._rate(x + 0.5 * dt * k2, u)
        k4 = self._rate(x + dt * k3, u)
        F = np.asarray(self._F(x, u)) * dt
        phi = np.eye(self.n) + F + 0.5 * F @ F
        self.x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.P = phi @ self.P @ phi.T + self.Q * dt

    def update(self, z: np.ndarray) -> None:
        H = self.H
        S = H @ self.P @ H.T + self.R
        K = np.linalg.solve(S, H @ self.P).T
        self.x = self.x + K @ (np.asarray(z, float) - H @ self.x)
        I_KH = np.eye(self.n) - K @ H
        self.P = I_KH @ self.P @ I_KH.T + K @ self.R @ K.T     # Joseph form: stays symmetric positive


__all__ = ["ExtendedKalmanFilter"]
