"""The naive baseline the benchmark compares against: COPS Goddard transcribed with CasADi Opti on one
global LGL polynomial, rebuilt from scratch for every solve (Opti's MX graph, no expansion, IPOPT
defaults, linear guess). This is what a straightforward script does; it is not used by the product.
"""
from __future__ import annotations

import casadi as ca

from ps_guidance.lgl import differentiation_matrix, lgl_nodes
from ps_guidance.problems.goddard_cops import C, D_C, H_C, M_C, T_MAX


def solve_goddard_with_opti(n_points: int, x0=(1.0, 0.0, 1.0), t0: float = 0.0) -> dict:
    """Build and solve; returns objective, iterations, status. N = ``n_points`` LGL points."""
    opti = ca.Opti()
    D = ca.DM(differentiation_matrix(n_points))
    tau = lgl_nodes(n_points)
    h, v, m = opti.variable(n_points), opti.variable(n_points), opti.variable(n_points)
    T = opti.variable(n_points)
    tf = opti.variable()
    half = (tf - t0) / 2
    drag = D_C * v ** 2 * ca.exp(-H_C * (h - 1))
    opti.subject_to(ca.mtimes(D, h) == half * v)
    opti.subject_to(ca.mtimes(D, v) == half * ((T - drag) / m - 1 / h ** 2))
    opti.subject_to(ca.mtimes(D, m) == half * (-T / C))
    opti.subject_to(opti.bounded(0, T, T_MAX))
    opti.subject_to(h >= 1)
    opti.subject_to(v >= 0)
    opti.subject_to(opti.bounded(M_C, m, 1))
    opti.subject_to(h[0] == x0[0])
    opti.subject_to(v[0] == x0[1])
    opti.subject_to(m[0] == x0[2])
    opti.subject_to(m[-1] == M_C)
    opti.subject_to(opti.bounded(t0 + 0.01, tf, 1.0))
    opti.minimize(-h[-1])
    s = (tau + 1) / 2
    opti.set_initial(h, 1 + 0.01 * s)
    opti.set_initial(v, 0.0)
    opti.set_initial(m, 1 - 0.4 * s)
    opti.set_initial(T, T_MAX / 2)
    opti.set_initial(tf, 0.2)
    opti.solver("ipopt", {"print_time": False, "detect_simple_bounds": True},
                {"print_level": 0, "sb": "yes", "tol": 1e-8})
    try:
        solution = opti.solve()
        objective = float(solution.value(h[-1]))
    except RuntimeError:
        objective = float("nan")
    stats = opti.stats()
    return {"objective": objective, "iterations": stats["iter_count"], "status": stats["return_status"]}


if __name__ == "__main__":
    print(solve_goddard_with_opti(40))
