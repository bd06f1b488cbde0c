"""Accuracy between the nodes: re-integrate the dynamics with the interpolated control.

Collocation only enforces the dynamics at the LGL nodes; between them the polynomial state can drift
from the true trajectory flown with the interpolated control (Rea Ch. 8: q_max held at the nodes but was
violated between them). For each segment the dynamics are integrated with scipy's DOP853 from the
collocated state at the segment start, with the control given by the segment's barycentric interpolant,
and compared with the state polynomial at ``samples`` points per segment:

    e_k = max_{t in segment k, states j} |x_ivp,j(t) - x_poly,j(t)| / s_j

with s_j the state's scale (declared or automatic), i.e. a relative error for well-scaled problems.
With ``whole_phase=True`` each phase is instead integrated open loop from its initial state, which is
the error a guidance system flying the plan would see.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ps_guidance.lgl import barycentric_matrix, lgl_basis


@dataclass(frozen=True)
class AccuracyReport:
    """Between-node error of a solution.

    max_error : the largest scaled error over everything checked.
    segment_errors : phase name -> scaled error per segment.
    state_errors : phase name -> state name -> max absolute error (physical units).
    """

    max_error: float
    segment_errors: dict
    state_errors: dict
    whole_phase: bool


def check_accuracy(solution, transcribed, *, samples: int = 25, whole_phase: bool = False,
                   rtol: float = 1e-10, atol: float = 1e-12) -> AccuracyReport:
    """Integrate each segment (or each phase) and report the between-node error (see module doc)."""
    p_all = transcribed.parameter_vector_all(solution.nlp.x, np.asarray(list(solution.runtime_parameters.values())))
    segment_errors, state_errors, overall = {}, {}, 0.0
    for phase in solution.phases:
        layout = transcribed.layouts[phase.name]
        dynamics = transcribed.dynamics[phase.name]
        state_names, control_names = layout.state_names, layout.control_names
        scale = layout.state_scale

        def control_at(t: float) -> np.ndarray:
            k = int(phase.segment_of(np.array([t]))[0])
            seg = phase.segments[k]
            basis = lgl_basis(seg.n_points)
            tau = 2.0 * (t - seg.t_start) / (seg.t_end - seg.t_start) - 1.0
            row = barycentric_matrix(basis.nodes, np.array([np.clip(tau, -1.0, 1.0)]), basis.barycentric)[0]
            return np.array([row @ phase.controls[n][seg.start:seg.stop] for n in control_names])

        def rhs(t, y):
            return np.asarray(dynamics(t, y, control_at(t), p_all)).ravel()

        spans = ([(phase.t0, phase.tf, 0)] if whole_phase
                 else [(s.t_start, s.t_end, s.start) for s in phase.segments])
        errors = []
        per_state = np.zeros(len(state_names))
        for t_start, t_end, start_index in spans:
            y0 = np.array([phase.states[n][start_index] for n in state_names])
            t_eval = np.linspace(t_start, t_end, samples)
            result = solve_ivp(rhs, (t_start, t_end), y0, method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval)
            if not result.success or result.y.shape[1] != samples:
                errors.append(np.inf)
                per_state[:] = np.inf
                continue
            polynomial = phase.interpolate(t_eval)
            difference = np.abs(result.y - np.vstack([polynomial[n] for n in state_names]))
            per_state = np.maximum(per_state, difference.max(axis=1))
            errors.append(float(np.max(difference / scale[:, None])))
        segment_errors[phase.name] = np.array(errors)
        state_errors[phase.name] = dict(zip(state_names, per_state.tolist()))
        overall = max(overall, float(np.max(errors)))
    return AccuracyReport(overall, segment_errors, state_errors, whole_phase)
