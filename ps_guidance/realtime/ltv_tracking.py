"""Inner loop of Yan (2006) Sec. 2.3.2: constrained linear-time-varying tracking of an outer-loop plan.

About the reference (X_ref, U_ref) of the current outer plan, the deviation obeys
δẊ = A(t) δX + B(t) δU with A = ∂f/∂X, B = ∂f/∂U on the reference (Eqs. 2.83–2.88), and the *total*
control must stay within the limits: U_min − U_ref ≤ δU ≤ U_max − U_ref (Eq. 2.85). The problem is
collocated on N LGL points over the rest of the outer window [t, t_end] (the same discretisation as the
outer loop, as in Yan's Table 2.3), which makes it a small convex QP:

    min  h Σ_k w_k ½(δX_kᵀ Q δX_k + δU_kᵀ R δU_k) + ½ δX_Nᵀ P_f δX_N
    s.t. Σ_l D_kl δX_l − h (A_k δX_k + B_k δU_k) = 0,  δX_0 = X̂(t) − X_ref(t),  bounds (2.85)

with h = (t_end − t)/2. A terminal *penalty* (not Yan's hard X_N = 0 of the outer loop) keeps the QP
feasible when noise pushes the state off the plan near the bounds.

Two solvers for the same QP:

* ``"active_set"`` (default): Q, R, P_f diagonal make the Hessian diagonal, so with δX_0 known and a set W
  of δU held at a bound, the equality-constrained QP has the closed form
  z_f = H_f⁻¹ C_fᵀ S⁻¹ r, S = C_f H_f⁻¹ C_fᵀ (one n·N Cholesky). A primal active-set loop adds violated
  bounds and drops wrongly-signed bound multipliers; it starts from the previous step's active set. About
  0.3–1 ms at 32 points (measured in bench/bench_yan.py), against 3 ms (DAQP) to 11 ms (qpOASES) through
  ``qpsol``: the CasADi call rebuilds and factorises the dense KKT each time.
* any CasADi ``qpsol`` plugin name (``"daqp"``, ``"qpoases"``, ``"osqp"``): the QP as CasADi expressions
  of the reference, built once; used as the cross-check in the tests and as the fallback when the active
  set loop hits its iteration cap.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.linalg import cho_factor, cho_solve

from ps_guidance.lgl import differentiation_matrix, lgl_nodes, lgl_weights


@dataclass(frozen=True)
class TrackingResult:
    times: np.ndarray            # (N,) node times, s
    delta_states: np.ndarray     # (N, n)
    delta_controls: np.ndarray   # (N, m)
    success: bool
    status: str
    solve_time_s: float          # QP call wall time

    def delta_control_at(self, t: float) -> np.ndarray:
        """δU at ``t`` (linear between nodes; the first nodes are ms apart, so this is the first-node law)."""
        return np.array([np.interp(t, self.times, self.delta_controls[:, j])
                         for j in range(self.delta_controls.shape[1])])


class LtvTrackingQP:
    """One built QP for ``points`` LGL nodes; :meth:`solve` per inner step (see the module docstring)."""

    def __init__(self, dynamics: ca.Function, points: int, q, r, p_final, u_lower, u_upper,
                 solver: str = "daqp", solver_options: dict | None = None, fallback: str = "daqp",
                 max_active_set_iterations: int = 20):
        n = dynamics.size1_in(0)
        m = dynamics.size1_in(1)
        self.n, self.m, self.points = n, m, points
        self.u_lower = np.asarray(u_lower, float).reshape(m)
        self.u_upper = np.asarray(u_upper, float).reshape(m)
        self.tau = lgl_nodes(points)
        weights = lgl_weights(points)
        D = differentiation_matrix(points)
        xs = ca.SX.sym("x", n)
        us = ca.SX.sym("u", m)
        f = dynamics(xs, us)
        self._jacobians = ca.Function("AB", [xs, us], [ca.jacobian(f, xs), ca.jacobian(f, us)])
        self._AB_map = self._jacobians.map(points)
        self.solver_name = solver
        self.max_active_set_iterations = max_active_set_iterations
        self._active: dict[int, int] = {}        # control index -> -1 (at lower) / +1 (at upper)
        self._q_diag = np.diag(np.atleast_2d(np.asarray(q, float))).copy()
        self._r_diag = np.diag(np.atleast_2d(np.asarray(r, float))).copy()
        self._p_diag = np.diag(np.atleast_2d(np.asarray(p_final, float))).copy()
        self._weights = weights
        self._DI = np.kron(D, np.eye(n))           # collocation derivative rows, state columns
        self._qp = None
        qp_solver = solver if solver != "active_set" else fallback
        if qp_solver is None:
            return
        x_ref = ca.SX.sym("x_ref", n, points)
        u_ref = ca.SX.sym("u_ref", m, points)
        h = ca.SX.sym("h")
        dx = ca.SX.sym("dx", n, points)
        du = ca.SX.sym("du", m, points)
        Q, R, P = (ca.DM(np.atleast_2d(np.asarray(v, float))) for v in (q, r, p_final))
        defects, cost = [], 0
        AB = self._jacobians.map(points)(x_ref, u_ref)
        A_all, B_all = AB                        # n x (n*points), n x (m*points)
        for k in range(points):
            A = A_all[:, k * n:(k + 1) * n]
            B = B_all[:, k * m:(k + 1) * m]
            derivative = sum(float(D[k, l]) * dx[:, l] for l in range(points))
            defects.append(derivative - h * (ca.mtimes(A, dx[:, k]) + ca.mtimes(B, du[:, k])))
            cost += h * float(weights[k]) * 0.5 * (ca.bilin(Q, dx[:, k], dx[:, k]) + ca.bilin(R, du[:, k], du[:, k]))
        cost += 0.5 * ca.bilin(P, dx[:, -1], dx[:, -1])
        variables = ca.vertcat(ca.vec(dx), ca.vec(du))
        parameters = ca.vertcat(ca.vec(x_ref), ca.vec(u_ref), h)
        qp = {"x": variables, "p": parameters, "f": cost, "g": ca.vertcat(*defects)}
        options = {"printLevel": "none", "error_on_fail": False} if qp_solver == "qpoases" else {"error_on_fail": False}
        if qp_solver == "osqp":
            options.update({"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "polish": True},
                            "warm_start_primal": True})
        options.update(solver_options or {})
        self._qp = ca.qpsol("ltv_tracking", qp_solver, qp, options)
        self._n_g = n * points
        self._n_x = n * points + m * points
        self._x0 = np.zeros(self._n_x)

    def solve(self, t: float, t_end: float, x_ref: np.ndarray, u_ref: np.ndarray, delta_x0: np.ndarray
              ) -> TrackingResult:
        """x_ref (N, n), u_ref (N, m): the outer plan at this QP's node times (see :meth:`node_times`)."""
        if self.solver_name == "active_set":
            started = time.perf_counter()
            result = self._solve_active_set(t, t_end, np.asarray(x_ref, float), np.asarray(u_ref, float),
                                            np.asarray(delta_x0, float))
            if result is not None:
                dx, du, status = result
                return TrackingResult(self.node_times(t, t_end), dx, du, True, status,
                                      time.perf_counter() - started)
            if self._qp is None:
                return TrackingResult(self.node_times(t, t_end), np.zeros((self.points, self.n)),
                                      np.zeros((self.points, self.m)), False, "active set did not converge",
                                      time.perf_counter() - started)
        return self._solve_qpsol(t, t_end, x_ref, u_ref, delta_x0)

    def _solve_active_set(self, t, t_end, x_ref, u_ref, delta_x0):
        """Primal active set on the condensed KKT (module docstring); None when it does not settle."""
        n, m, N = self.n, self.m, self.points
        h = 0.5 * (t_end - t)
        A_all, B_all = (np.asarray(v) for v in self._AB_map(x_ref.T, u_ref.T))
        # C z = 0 over z = [δX_0..δX_{N-1}, δU_0..δU_{N-1}] (node-major), rows = n·N defects
        C_x = self._DI.copy()
        C_u = np.zeros((n * N, m * N))
        for k in range(N):
            rows = slice(n * k, n * k + n)
            C_x[rows, rows] -= h * A_all[:, k * n:(k + 1) * n]
            C_u[rows, m * k:m * k + m] = -h * B_all[:, k * m:(k + 1) * m]
        rhs = -C_x[:, :n] @ delta_x0
        C = np.hstack([C_x[:, n:], C_u])                  # free states of nodes 1..N-1, then all controls
        hx = (h * self._weights[1:, None] * self._q_diag[None, :])
        hx[-1] += self._p_diag
        hu = h * self._weights[:, None] * self._r_diag[None, :]
        H = np.concatenate([hx.reshape(-1), hu.reshape(-1)])
        n_xf = n * (N - 1)
        lower = np.minimum((self.u_lower[None, :] - u_ref).reshape(-1), 0.0)
        upper = np.maximum((self.u_upper[None, :] - u_ref).reshape(-1), 0.0)
        active = {j: v for j, v in self._active.items() if j < lower.size}      # warm: last step's set
        for iteration in range(self.max_active_set_iterations):
            fixed = np.array(sorted(active), dtype=int)
            free_u = np.setdiff1d(np.arange(m * N), fixed)
            columns = np.concatenate([np.arange(n_xf), n_xf + free_u])
            z = np.zeros(H.size)
            if fixed.size:
                z[n_xf + fixed] = [lower[j] if active[j] < 0 else upper[j] for j in fixed]
            r = rhs - C[:, n_xf + fixed] @ z[n_xf + fixed] if fixed.size else rhs
            Cf = C[:, columns]
            Hinv = 1.0 / H[columns]
            try:
                factor = cho_factor((Cf * Hinv) @ Cf.T, check_finite=False)
            except np.linalg.LinAlgError:
                return None
            y = cho_solve(factor, r, check_finite=False)
            z[columns] = Hinv * (Cf.T @ y)
            du = z[n_xf:]
            # bound multipliers of the held controls (stationarity H z - C^T y = mu_lower - mu_upper):
            # a control held at its lower bound needs mu >= 0, at its upper bound mu <= 0
            gradient = H[n_xf + fixed] * z[n_xf + fixed] - C[:, n_xf + fixed].T @ y
            wrong = [int(j) for j, g in zip(fixed, gradient)
                     if (active[int(j)] < 0 and g < -1e-9) or (active[int(j)] > 0 and g > 1e-9)]
            if wrong:                     # release first: a stale warm set must not drive the additions
                for j in wrong:
                    del active[j]
                continue
            violation_low = lower - du
            violation_up = du - upper
            worst = np.maximum(violation_low, violation_up)
            worst[fixed] = -np.inf
            violated = np.flatnonzero(worst > 1e-9)
            if violated.size == 0:
                self._active = active
                dx = np.vstack([delta_x0[None, :], z[:n_xf].reshape(N - 1, n)])
                return dx, du.reshape(N, m), f"active set converged ({iteration + 1} solves, {fixed.size} bounds)"
            for j in violated:
                active[int(j)] = -1 if violation_low[j] > 0 else 1
        self._active = {}
        return None

    def _solve_qpsol(self, t, t_end, x_ref, u_ref, delta_x0) -> TrackingResult:
        n, m, N = self.n, self.m, self.points
        h = 0.5 * (t_end - t)
        lbx = np.full(self._n_x, -np.inf)
        ubx = np.full(self._n_x, np.inf)
        lbx[:n] = ubx[:n] = delta_x0
        du_lower = (self.u_lower[None, :] - u_ref).reshape(-1)
        du_upper = (self.u_upper[None, :] - u_ref).reshape(-1)
        lbx[n * N:] = np.minimum(du_lower, 0.0)    # the reference itself may sit just outside by round-off
        ubx[n * N:] = np.maximum(du_upper, 0.0)
        p = np.concatenate([np.asarray(x_ref, float).reshape(-1), np.asarray(u_ref, float).reshape(-1), [h]])
        started = time.perf_counter()
        result = self._qp(x0=self._x0, p=p, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        elapsed = time.perf_counter() - started
        stats = self._qp.stats()
        z = np.asarray(result["x"]).ravel()
        success = bool(stats.get("success", False)) and np.all(np.isfinite(z))
        if success:
            self._x0 = z
        dx = z[:n * N].reshape(N, n)
        du = z[n * N:].reshape(N, m)
        return TrackingResult(self.node_times(t, t_end), dx, du, success, str(stats.get("return_status", "")),
                              elapsed)

    def node_times(self, t: float, t_end: float) -> np.ndarray:
        return t + 0.5 * (t_end - t) * (self.tau + 1.0)


__all__ = ["LtvTrackingQP", "TrackingResult"]
