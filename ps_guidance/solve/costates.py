"""Costate estimation: covector mapping with the closure condition.

Covector mapping (Fahroo & Ross 2001; sign for CasADi's Lagrangian f + ν_gᵀ g and the defect
g = D X̃ - h F̃):   λ̃_i = -ν_i / w_i   per segment, in NLP (scaled) units, and in physical units

    λ_i = λ̃_i · s_J / s_x        (costate of J_min = sign·J with respect to the physical state).

Why a closure step: the LGL KKT system can leave the multipliers non-unique. On problems where H_u
carries no information about λ (Garg et al. 2010), the returned ν contain an arbitrary multiple of an
oscillating null vector and the raw mapping stalls at 1e-3–1e-2. The discrete adjoint equations hold at
every node except the segment ends; imposing them there too is equivalent to the transversality /
continuity ("closure") conditions

    λ_N = ∂Φ̃/∂x̃_N + Σ_b ν_b ∂ψ̃_b/∂x̃_N      at a phase end with a free final state,
    λ_1 = -(∂Φ̃/∂x̃_1 + Σ_b ν_b ∂ψ̃_b/∂x̃_1)    at a phase start with a free initial state,
    λ^k_N = λ^{k+1}_1                          at a soft knot,

where b runs over boundary and link rows. The solver's multipliers are moved, within the null space of
the active-constraint Jacobian (so the KKT conditions still hold exactly), to the member that best meets
those conditions in least squares. If that null space is empty the multipliers are unique and
nothing changes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ps_guidance.lgl import lgl_basis


@dataclass(frozen=True)
class ClosureReport:
    """Diagnostics: dimension of the multiplier null space, closure residual before and after."""

    null_space_dimension: int
    residual_before: float
    residual_after: float


def apply_closure(transcribed, x, p, lam_x, lam_g, jac_g, max_size: int = 4000, candidate_rtol: float = 1e-3,
                  kkt_tolerance: float = 1e-6, activity_tolerance: float = 1e-7, bounds=None):
    """Return (corrected lam_g, ClosureReport). ``jac_g`` is the nlpsol's ``nlp_jac_g`` Function.

    ``bounds`` (lbx, ubx, lbg, ubg): the bounds the NLP was solved with, default the transcription's. A
    :class:`Solver` passes its current ones (a fixed initial state, a moved time window): they decide
    the active sets."""
    lbx, ubx, lbg, ubg = ((transcribed.lbx, transcribed.ubx, transcribed.lbg, transcribed.ubg)
                          if bounds is None else bounds)
    n_g = lam_g.size
    if n_g == 0 or x.size > max_size:
        return lam_g, ClosureReport(0, float("nan"), float("nan"))
    jacobian = np.asarray(jac_g(x, p)[1].full())
    # Active sets by distance to the bounds, not by multiplier size: an interior point method leaves
    # multipliers of order mu/distance on inactive bounds, which a magnitude test would misread.
    g = np.asarray(jac_g(x, p)[0]).ravel()
    at_bound_g = np.minimum(np.abs(g - lbg), np.abs(ubg - g)) <= activity_tolerance
    active_rows = np.nonzero((lbg == ubg) | at_bound_g)[0]
    at_bound_x = np.minimum(np.abs(x - lbx), np.abs(ubx - x)) <= activity_tolerance
    free_columns = (lbx < ubx) & ~at_bound_x
    position_in_active = -np.ones(n_g, dtype=int)
    position_in_active[active_rows] = np.arange(active_rows.size)

    # Closure equations C ν_A = b, on the active multipliers.
    rows_c, rhs = [], []
    boundary_rows = np.nonzero(transcribed.row_kinds == 2)[0]
    mayer_gradient = np.asarray(transcribed.mayer_gradient(x, p)).ravel()

    def new_row():
        return np.zeros(active_rows.size)

    for layout in transcribed.layouts.values():
        mesh = layout.mesh
        d2_states = {name for pair in layout.d2_pairs for name in pair}
        for j, name in enumerate(layout.state_names):
            if name in d2_states:
                continue
            # soft knots: λ^k_N - λ^{k+1}_1 = 0
            for k in range(mesh.n_segments - 1):
                left, right = layout.defect_rows[k][-1, j], layout.defect_rows[k + 1][0, j]
                w_left, w_right = lgl_basis(mesh.points[k]).weights[-1], lgl_basis(mesh.points[k + 1]).weights[0]
                if position_in_active[left] < 0 or position_in_active[right] < 0:
                    continue
                row = new_row()
                row[position_in_active[left]] = -1.0 / w_left
                row[position_in_active[right]] = 1.0 / w_right
                rows_c.append(row)
                rhs.append(0.0)
            # phase ends with a free state variable
            for end, segment, node, sign in (("final", -1, -1, 1.0), ("initial", 0, 0, -1.0)):
                column = layout.state_index[node, j]
                if column < 0 or not free_columns[column]:
                    continue
                defect_row = layout.defect_rows[segment][node, j]
                if position_in_active[defect_row] < 0:
                    continue
                weight = lgl_basis(mesh.points[segment]).weights[node]
                row = new_row()
                row[position_in_active[defect_row]] = -1.0 / weight
                for b in boundary_rows:
                    if position_in_active[b] >= 0 and jacobian[b, column] != 0.0:
                        row[position_in_active[b]] -= sign * jacobian[b, column]
                rows_c.append(row)
                rhs.append(sign * mayer_gradient[column])
    if not rows_c:
        return lam_g, ClosureReport(0, 0.0, 0.0)
    closure = np.array(rows_c)
    rhs = np.array(rhs)
    nu = lam_g[active_rows].copy()
    residual_before = float(np.max(np.abs(closure @ nu - rhs)))

    active_jacobian = jacobian[np.ix_(active_rows, np.nonzero(free_columns)[0])]
    if active_jacobian.shape[1] == 0:
        candidates, singular_of = np.eye(active_rows.size), np.zeros(active_rows.size)
    else:
        u, singular, _ = np.linalg.svd(active_jacobian, full_matrices=True)
        singular_of = np.concatenate([singular, np.zeros(u.shape[1] - singular.size)])
        # Candidates: left singular vectors with s < candidate_rtol·s_max. At a converged (not exact)
        # optimum a degenerate direction only has a small singular value (Garg, N = 20: 1e-7·s_max,
        # next 1e-2), so machine-precision rank tests miss it.
        keep = singular_of < candidate_rtol * (singular[0] if singular.size else 1.0)
        candidates, singular_of = u[:, keep], singular_of[keep]
    # Accept the correction only if it keeps the Lagrangian stationary: the change of the KKT residual,
    # |Jᵀ Δν| on the free variables, must stay below kkt_tolerance times the size of the multiplier
    # terms |J|ᵀ|ν|; else drop the candidate with the largest singular value and retry.
    reference = max(float(np.max(np.abs(active_jacobian).T @ np.abs(nu))) if active_jacobian.size else 0.0, 1e-300)
    order = np.argsort(singular_of)
    candidates = candidates[:, order]
    nu_corrected = nu
    while candidates.shape[1] > 0:
        coefficients, *_ = np.linalg.lstsq(closure @ candidates, rhs - closure @ nu, rcond=None)
        delta = candidates @ coefficients
        stationarity_change = np.max(np.abs(active_jacobian.T @ delta)) if active_jacobian.size else 0.0
        if stationarity_change <= kkt_tolerance * reference:
            nu_corrected = nu + delta
            break
        candidates = candidates[:, :-1]
    dimension = candidates.shape[1]
    nu = nu_corrected
    corrected = lam_g.copy()
    corrected[active_rows] = nu
    residual_after = float(np.max(np.abs(closure @ nu - rhs)))
    return corrected, ClosureReport(dimension, residual_before, residual_after)
