"""Problem + mesh -> one CasADi SX NLP, built once (Rea 2001 Ch. 2–3, 5; Fahroo & Ross 2001).

For every segment k of a phase (N_k LGL points τ_i, half-length h_k = (f_{k+1} - f_k)(tf - t0)/2):

    defect_k  =  X̃_k Dᵀ  -  h_k · F(t, X, U, p) / s_x  = 0          (Rea eq. 3.11, scaled by the state scale)

with X = shift + s_x X̃ the physical states. With the D² option (Rea Ch. 5.1) a declared pair
(position q, velocity v = q̇) keeps only q̃ in the decision vector; v = s_q q̃ Dᵀ / h_k and

    defect_k  =  q̃_k (D²)ᵀ  -  h_k² · a(t, X, U, p) / s_q = 0,

with v continuous at knots by an extra equality. Lagrange cost by Gauss–Lobatto quadrature,
∫ L dt ≈ Σ_k h_k Σ_i w_i L_i. The NLP minimises f = sign · (Φ + Σ ∫ L) / s_J.

Decision vector per phase: [t̃0, t̃f, X̃ (node-major), Ũ (node-major)], then static parameters.
Initial/final state values are **variable bounds** (lbx = ubx), as Rea App. H.10 advises and as a
real-time engine needs: changing them does not rebuild anything. Runtime parameters are the NLP's
parameter vector ``p``.

N convention: each segment has N_k LGL *points* (thesis N).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ps_guidance.lgl import lgl_basis
from ps_guidance.ocp import Endpoints, Phase, PhaseEndpoints, Problem, Values
from ps_guidance.ocp.variables import default_scale, endpoint_bounds, endpoint_guess
from ps_guidance.transcription.mesh import Mesh, PhaseMesh


@dataclass(frozen=True)
class TranscriptionOptions:
    """How to transcribe.

    second_order : use the D² method for every pair declared with ``Phase.declare_second_order``.
    continuous_controls : share the control variable at soft knots (continuous control). With False
        each segment has its own controls and the control may jump at a knot (Rea's soft knot).
    objective_scale : divides the objective (default: the problem's, else |J(initial guess)|, else 1).
    """

    second_order: bool = False
    continuous_controls: bool = True
    objective_scale: float | None = None


@dataclass(frozen=True, eq=False)
class PhaseLayout:
    """Where a phase lives in the NLP vectors. Index arrays are into w (decision vector) or g.

    state_index : (n_state_nodes, n_states) indices into w, -1 for D² velocities (not variables).
    control_index : (n_control_nodes, n_controls) indices into w.
    defect_rows : per segment, (N_k, n_states) rows of g; -1 where a state has no defect (D² velocity).
    d2_velocity_rows : per D² velocity state name, (n_state_nodes,) rows of g holding its bounds
        (path-type rows v_i within [lower, upper]); initial/final velocity values live there too.
    path_rows : (n_control_nodes, n_path) rows of g.
    control_on_collocation : for each (segment, node) entry, its control node.
    """

    name: str
    mesh: PhaseMesh
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    path_names: tuple[str, ...]
    t0_index: int
    tf_index: int
    state_index: np.ndarray
    control_index: np.ndarray
    defect_rows: tuple[np.ndarray, ...]
    d2_velocity_rows: dict
    d2_pairs: tuple[tuple[str, str], ...]
    path_rows: np.ndarray
    duration_row: int
    state_scale: np.ndarray
    state_shift: np.ndarray
    control_scale: np.ndarray
    control_shift: np.ndarray
    path_scale: np.ndarray
    time_scale: float
    control_on_collocation: np.ndarray
    continuous_controls: bool

    @property
    def n_control_nodes(self) -> int:
        return self.control_index.shape[0]

    def control_node_fractions(self) -> np.ndarray:
        return self.mesh.state_node_fractions if self.continuous_controls else self.mesh.collocation_fractions


@dataclass(eq=False)
class TranscribedProblem:
    """The built NLP and everything needed to read solutions back. Built once by :func:`transcribe`."""

    problem: Problem
    mesh: Mesh
    options: TranscriptionOptions
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    parameter_values: np.ndarray
    w_scale: np.ndarray
    w_shift: np.ndarray
    layouts: dict
    static_index: dict
    runtime_index: dict
    boundary_rows: dict
    link_rows: list
    objective_scale: float
    trajectory: ca.Function           # (w, p) -> per phase t0, tf, X (ns x M), U (nu x Mu)
    objective_parts: ca.Function      # (w, p) -> (Mayer, Lagrange per phase), physical, unsigned
    mayer_gradient: ca.Function       # (w, p) -> ∂(sign Φ / s_J)/∂w
    dynamics: dict                    # phase -> Function(t, x, u, p_all) -> ẋ (physical)
    lagrange: dict                    # phase -> Function(t, x, u, p_all) -> L (physical) or None
    path_functions: dict              # phase -> Function(t, x, u, p_all) -> g (physical) or None
    build_time_s: float = 0.0
    row_kinds: np.ndarray = field(default=None)   # per g row: 0 defect, 1 path, 2 other

    @property
    def n_variables(self) -> int:
        return self.lbx.size

    @property
    def n_constraints(self) -> int:
        return self.lbg.size

    @property
    def layout_key(self) -> tuple:
        """Identifies the NLP shape: equal keys mean raw NLP vectors can be reused as a warm start."""
        return (self.problem.name, self.mesh, self.options, self.n_variables, self.n_constraints)

    def phase_layout(self, name: str) -> PhaseLayout:
        return self.layouts[name]

    def parameter_vector_all(self, w: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Static parameters (physical, from w) followed by runtime parameters: the ``p`` argument
        of the per-phase dynamics/path/Lagrange functions."""
        static = [self.w_shift[i] + self.w_scale[i] * w[i] for i in self.static_index.values()]
        return np.concatenate([np.asarray(static, dtype=float), np.asarray(p, dtype=float).ravel()])


class _Blocks:
    """Accumulates decision-variable or constraint blocks with their bounds; returns row indices."""

    def __init__(self):
        self.expressions, self.lower, self.upper = [], [], []
        self.size = 0

    def add(self, expression, lower, upper) -> np.ndarray:
        expression = ca.vec(expression)   # column-major: node-major for (1 x n) and (n_s x n) blocks
        n = expression.numel()
        self.expressions.append(expression)
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float).ravel(order="F"), (n,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float).ravel(order="F"), (n,)).copy())
        rows = np.arange(self.size, self.size + n)
        self.size += n
        return rows


def _phase_time_bounds(spec) -> tuple[float, float]:
    bounds = endpoint_bounds(spec)
    return bounds if bounds is not None else (-math.inf, math.inf)


def _phase_time_guess(spec, name: str) -> float:
    guess = endpoint_guess(spec)
    if guess is None:
        raise ValueError(f"{name}: give a finite guess (Free(..., guess=...)) for a free time")
    return guess


def transcribe(problem: Problem, mesh: Mesh | None = None, options: TranscriptionOptions | None = None,
               *, points: int = 20, segments: int = 1) -> TranscribedProblem:
    """Build the NLP for ``problem`` on ``mesh`` (default: ``segments`` × ``points`` LGL points per phase)."""
    started = time.perf_counter()
    options = options or TranscriptionOptions()
    mesh = mesh or Mesh.uniform(problem, points, segments)
    if not problem.phases:
        raise ValueError("problem has no phases")

    variables = _Blocks()
    constraints = _Blocks()
    guess_parts: list[np.ndarray] = []
    scale_parts: list[np.ndarray] = []
    shift_parts: list[np.ndarray] = []
    row_kind_parts: list[np.ndarray] = []

    def add_variable(n_rows, n_cols, lower, upper, guess, scale, shift, name):
        symbol = ca.SX.sym(name, n_rows, n_cols)
        indices = variables.add(symbol, lower, upper)
        size = n_rows * n_cols
        guess_parts.append(np.broadcast_to(np.asarray(guess, dtype=float).ravel(order="F"), (size,)).copy())
        scale_parts.append(np.broadcast_to(np.asarray(scale, dtype=float).ravel(order="F"), (size,)).copy())
        shift_parts.append(np.broadcast_to(np.asarray(shift, dtype=float).ravel(order="F"), (size,)).copy())
        return symbol, indices.reshape((n_rows, n_cols), order="F")

    def add_constraint(expression, lower, upper, kind):
        rows = constraints.add(expression, lower, upper)
        row_kind_parts.append(np.full(rows.size, kind))
        return rows

    # ---- phase variables ---------------------------------------------------------------------
    phase_symbols = {}
    pending_layout = {}
    for phase in problem.phases:
        phase_mesh = mesh[phase.name]
        if phase.dynamics_function is None:
            raise ValueError(f"phase {phase.name}: no dynamics")
        d2_pairs = tuple((pair.position, pair.velocity) for pair in phase.second_order_pairs) if options.second_order else ()
        d2_velocities = {v for _, v in d2_pairs}
        n_states, n_controls = len(phase.states), len(phase.controls)
        n_nodes = phase_mesh.n_state_nodes
        n_control_nodes = n_nodes if options.continuous_controls else phase_mesh.n_collocation_nodes

        t0_bounds, tf_bounds = _phase_time_bounds(phase.t0), _phase_time_bounds(phase.tf)
        t0_guess = _phase_time_guess(phase.t0, f"{phase.name}.t0")
        tf_guess = _phase_time_guess(phase.tf, f"{phase.name}.tf")
        time_scale = phase.time_scale or default_scale(*t0_bounds, (t0_guess, tf_guess, *tf_bounds))
        t0_scaled, t0_index = add_variable(1, 1, np.array(t0_bounds[0]) / time_scale, np.array(t0_bounds[1]) / time_scale,
                                           t0_guess / time_scale, time_scale, 0.0, f"{phase.name}_t0")
        tf_scaled, tf_index = add_variable(1, 1, np.array(tf_bounds[0]) / time_scale, np.array(tf_bounds[1]) / time_scale,
                                           tf_guess / time_scale, time_scale, 0.0, f"{phase.name}_tf")
        t0, tf = time_scale * t0_scaled, time_scale * tf_scaled

        # States: (ns x M) with per-row bounds; endpoint values tighten the first/last column.
        state_scale = np.array([s.resolved_scale() for s in phase.states])
        state_shift = np.array([s.shift for s in phase.states])
        fractions = phase_mesh.state_node_fractions
        state_rows_x = []  # physical per-state rows of X (SX), filled below
        state_index = -np.ones((n_nodes, n_states), dtype=int)
        for j, state in enumerate(phase.states):
            if state.name in d2_velocities:
                state_rows_x.append(None)
                continue
            lower = np.full(n_nodes, state.lower)
            upper = np.full(n_nodes, state.upper)
            for node, spec in ((0, state.initial), (-1, state.final)):
                bounds = endpoint_bounds(spec)
                if bounds is not None:
                    lower[node], upper[node] = max(bounds[0], state.lower), min(bounds[1], state.upper)
            start, end = state.default_guess()
            guess = start + (end - start) * fractions
            scaled, idx = add_variable(1, n_nodes, (lower - state.shift) / state_scale[j],
                                       (upper - state.shift) / state_scale[j],
                                       (guess - state.shift) / state_scale[j], state_scale[j], state.shift,
                                       f"{phase.name}_{state.name}")
            state_index[:, j] = idx.ravel()
            state_rows_x.append(state.shift + state_scale[j] * scaled)

        control_scale = np.array([c.resolved_scale() for c in phase.controls]) if n_controls else np.zeros(0)
        control_shift = np.array([c.shift for c in phase.controls]) if n_controls else np.zeros(0)
        control_fractions = fractions if options.continuous_controls else phase_mesh.collocation_fractions
        control_rows, control_index = [], np.zeros((n_control_nodes, n_controls), dtype=int)
        for j, control in enumerate(phase.controls):
            start, end = control.default_guess()
            guess = start + (end - start) * control_fractions
            lower, upper = np.full(n_control_nodes, control.lower), np.full(n_control_nodes, control.upper)
            bounds = endpoint_bounds(control.initial)
            if bounds is not None:
                lower[0], upper[0] = max(bounds[0], control.lower), min(bounds[1], control.upper)
            scaled, idx = add_variable(1, n_control_nodes, (lower - control.shift) / control_scale[j],
                                       (upper - control.shift) / control_scale[j],
                                       (guess - control.shift) / control_scale[j], control_scale[j], control.shift,
                                       f"{phase.name}_{control.name}")
            control_index[:, j] = idx.ravel()
            control_rows.append(control.shift + control_scale[j] * scaled)
        U = ca.vertcat(*control_rows) if control_rows else ca.SX(0, n_control_nodes)
        phase_symbols[phase.name] = dict(t0=t0, tf=tf, rows=state_rows_x, U=U, d2_pairs=d2_pairs)
        pending_layout[phase.name] = dict(
            t0_index=int(t0_index[0, 0]), tf_index=int(tf_index[0, 0]), state_index=state_index,
            control_index=control_index, state_scale=state_scale, state_shift=state_shift,
            control_scale=control_scale, control_shift=control_shift, time_scale=time_scale)

    # ---- static parameters -------------------------------------------------------------------
    static_index, static_physical = {}, {}
    for parameter in problem.static_parameters:
        scale = parameter.resolved_scale()
        symbol, idx = add_variable(1, 1, (parameter.lower - parameter.shift) / scale,
                                   (parameter.upper - parameter.shift) / scale,
                                   (parameter.default_guess() - parameter.shift) / scale, scale, parameter.shift,
                                   parameter.name)
        static_index[parameter.name] = int(idx[0, 0])
        static_physical[parameter.name] = parameter.shift + scale * symbol
    runtime_symbols = ca.SX.sym("p", len(problem.runtime_parameters))
    runtime_index = {rp.name: i for i, rp in enumerate(problem.runtime_parameters)}
    parameter_items = dict(static_physical)
    parameter_items.update({rp.name: runtime_symbols[i] for i, rp in enumerate(problem.runtime_parameters)})
    parameter_column = ca.vertcat(*parameter_items.values()) if parameter_items else ca.SX(0, 1)
    parameter_values_namespace = Values(parameter_items)
    n_parameters_all = parameter_column.numel()

    # ---- per-phase dynamics, defects, path constraints, quadrature ------------------------------
    lagrange_total = {}
    dynamics_functions, lagrange_functions, path_functions = {}, {}, {}
    layouts = {}
    endpoint_views = {}
    for phase in problem.phases:
        phase_mesh = mesh[phase.name]
        symbols, info = phase_symbols[phase.name], pending_layout[phase.name]
        t0, tf, U = symbols["t0"], symbols["tf"], symbols["U"]
        d2_pairs = symbols["d2_pairs"]
        n_states, n_controls = len(phase.states), len(phase.controls)
        names = phase.state_names
        state_scale = info["state_scale"]
        duration = tf - t0

        f_dynamics, f_lagrange, f_path = _phase_functions(phase, n_parameters_all, list(parameter_items))
        dynamics_functions[phase.name], lagrange_functions[phase.name] = f_dynamics, f_lagrange
        path_functions[phase.name] = f_path
        _check_second_order(phase, d2_pairs, f_dynamics, n_parameters_all)

        # D² velocities: v = s_q q̃ Dᵀ / h_k per segment; knot nodes take the left segment's value.
        rows = list(symbols["rows"])
        velocity_right_at_knots = {}
        for position, velocity in d2_pairs:
            q = rows[names.index(position)]
            pieces, right_values = [], []
            for k in range(phase_mesh.n_segments):
                basis = lgl_basis(phase_mesh.points[k])
                offset = phase_mesh.segment_state_offsets[k]
                h_k = 0.5 * (phase_mesh.breaks[k + 1] - phase_mesh.breaks[k]) * duration
                q_k = q[:, offset:offset + basis.n_points]
                v_k = ca.mtimes(q_k, ca.DM(basis.differentiation.T)) / h_k
                pieces.append(v_k if k == 0 else v_k[:, 1:])
                if k > 0:
                    right_values.append(v_k[:, 0])
            rows[names.index(velocity)] = ca.horzcat(*pieces)
            velocity_right_at_knots[velocity] = right_values
        X = ca.vertcat(*rows)  # physical, ns x M
        node_times = t0 + duration * ca.DM(phase_mesh.state_node_fractions).T

        defect_rows = []
        d2_velocity_set = {v for _, v in d2_pairs}
        d2_position_of = {p: v for p, v in d2_pairs}
        lagrange_sum = 0
        for k in range(phase_mesh.n_segments):
            basis = lgl_basis(phase_mesh.points[k])
            offset = phase_mesh.segment_state_offsets[k]
            n_k = basis.n_points
            h_k = 0.5 * (phase_mesh.breaks[k + 1] - phase_mesh.breaks[k]) * duration
            X_k = X[:, offset:offset + n_k]
            t_k = node_times[:, offset:offset + n_k]
            if options.continuous_controls:
                U_k = U[:, offset:offset + n_k]
            else:
                start = int(np.sum(phase_mesh.points[:k]))
                U_k = U[:, start:start + n_k]
            P_k = ca.repmat(parameter_column, 1, n_k)
            F_k = f_dynamics.map(n_k)(t_k, X_k, U_k, P_k)
            D = ca.DM(basis.differentiation.T)
            rows_k = -np.ones((n_k, n_states), dtype=int)
            for j, name in enumerate(names):
                if name in d2_velocity_set:
                    continue
                if name in d2_position_of:
                    acceleration = F_k[names.index(d2_position_of[name]), :]
                    q_scaled = (X_k[j, :] - info["state_shift"][j]) / state_scale[j]
                    defect = ca.mtimes(ca.mtimes(q_scaled, D), D) - h_k ** 2 * acceleration / state_scale[j]
                else:
                    x_scaled = (X_k[j, :] - info["state_shift"][j]) / state_scale[j]
                    defect = ca.mtimes(x_scaled, D) - h_k * F_k[j, :] / state_scale[j]
                rows_k[:, j] = add_constraint(defect, 0.0, 0.0, 0)
            defect_rows.append(rows_k)
            if f_lagrange is not None:
                L_k = f_lagrange.map(n_k)(t_k, X_k, U_k, P_k)
                lagrange_sum = lagrange_sum + h_k * ca.mtimes(L_k, ca.DM(basis.weights))
        lagrange_total[phase.name] = lagrange_sum

        # D² velocity rows: bounds of v at every node (initial/final values at the ends), and
        # continuity of v across knots.
        d2_velocity_rows = {}
        for velocity in d2_velocity_set:
            j = names.index(velocity)
            state = phase.states[j]
            lower = np.full(X.shape[1], state.lower)
            upper = np.full(X.shape[1], state.upper)
            for node, spec in ((0, state.initial), (-1, state.final)):
                bounds = endpoint_bounds(spec)
                if bounds is not None:
                    lower[node], upper[node] = max(bounds[0], state.lower), min(bounds[1], state.upper)
            d2_velocity_rows[velocity] = add_constraint(
                (X[j, :] - state.shift) / state_scale[j], (lower - state.shift) / state_scale[j],
                (upper - state.shift) / state_scale[j], 1)
            for knot, right in enumerate(velocity_right_at_knots[velocity]):
                left = X[j, phase_mesh.segment_state_offsets[knot + 1]]
                add_constraint((left - right) / state_scale[j], 0.0, 0.0, 2)

        # Path constraints at the control nodes (distinct nodes, or every (segment, node) entry).
        n_path = len(phase.path_constraints)
        path_scale = np.array([c.resolved_scale() for c in phase.path_constraints])
        if options.continuous_controls:
            X_c, t_c = X, node_times
        else:
            collocation_to_state = phase_mesh.state_node_of_collocation()
            X_c = ca.horzcat(*[X[:, int(i)] for i in collocation_to_state])
            t_c = t0 + duration * ca.DM(phase_mesh.collocation_fractions).T
        n_control_nodes = X_c.shape[1]
        path_rows = np.zeros((n_control_nodes, n_path), dtype=int)
        if n_path:
            G = f_path.map(n_control_nodes)(t_c, X_c, U, ca.repmat(parameter_column, 1, n_control_nodes))
            for j, constraint in enumerate(phase.path_constraints):
                path_rows[:, j] = add_constraint(G[j, :] / path_scale[j], constraint.lower / path_scale[j],
                                                 constraint.upper / path_scale[j], 1)

        # Monotonic states (Rea eq. 6.26), in scaled units: ±(x̃_{i+1} - x̃_i) <= 0.
        for name, direction in phase.monotonic_states:
            j = names.index(name)
            x_scaled = (X[j, :] - info["state_shift"][j]) / state_scale[j]
            difference = x_scaled[:, 1:] - x_scaled[:, :-1]
            add_constraint(difference if direction == "decreasing" else -difference, -math.inf, 0.0, 2)

        # Duration: tf - t0 >= min_duration keeps 2/(tf - t0) finite.
        t0_bounds, tf_bounds = _phase_time_bounds(phase.t0), _phase_time_bounds(phase.tf)
        both_fixed = t0_bounds[0] == t0_bounds[1] and tf_bounds[0] == tf_bounds[1]
        duration_row = -1
        if not both_fixed:
            min_duration = phase.min_duration if phase.min_duration is not None else 1e-6 * info["time_scale"]
            duration_row = int(add_constraint(duration / info["time_scale"], min_duration / info["time_scale"],
                                              math.inf, 2)[0])

        endpoint_views[phase.name] = PhaseEndpoints(
            t0, tf, Values({n: X[j, 0] for j, n in enumerate(names)}),
            Values({n: X[j, -1] for j, n in enumerate(names)}))
        if options.continuous_controls:
            control_on_collocation = phase_mesh.state_node_of_collocation()
        else:
            control_on_collocation = np.arange(phase_mesh.n_collocation_nodes)
        layouts[phase.name] = PhaseLayout(
            name=phase.name, mesh=phase_mesh, state_names=tuple(names), control_names=tuple(phase.control_names),
            path_names=tuple(c.name for c in phase.path_constraints), t0_index=info["t0_index"],
            tf_index=info["tf_index"], state_index=info["state_index"], control_index=info["control_index"],
            defect_rows=tuple(defect_rows), d2_velocity_rows=d2_velocity_rows, d2_pairs=d2_pairs,
            path_rows=path_rows, duration_row=duration_row, state_scale=state_scale,
            state_shift=info["state_shift"], control_scale=info["control_scale"],
            control_shift=info["control_shift"], path_scale=path_scale, time_scale=info["time_scale"],
            control_on_collocation=control_on_collocation, continuous_controls=options.continuous_controls)
        phase_symbols[phase.name]["X"] = X

    # ---- boundary constraints and links --------------------------------------------------------
    endpoints = Endpoints(endpoint_views, parameter_values_namespace)
    boundary_rows = {}
    for constraint in problem.boundary_constraints:
        scale = constraint.resolved_scale()
        boundary_rows[constraint.name] = int(add_constraint(ca.SX(constraint.function(endpoints)) / scale,
                                                            constraint.lower / scale, constraint.upper / scale, 2)[0])
    link_rows = []
    for link in problem.links:
        first, second = endpoint_views[link.first], endpoint_views[link.second]
        layout_b = layouts[link.second]
        for name in link.continuous:
            scale = layout_b.state_scale[layout_b.state_names.index(name)]
            row = add_constraint((second.initial[name] - first.final[name]) / scale, 0.0, 0.0, 2)
            link_rows.append((link.first, link.second, name, int(row[0])))
        for name, lower, upper in link.jumps:
            scale = layout_b.state_scale[layout_b.state_names.index(name)]
            row = add_constraint((second.initial[name] - first.final[name]) / scale, lower / scale, upper / scale, 2)
            link_rows.append((link.first, link.second, f"jump:{name}", int(row[0])))
        time_scale = layout_b.time_scale
        row = add_constraint((second.t0 - first.tf) / time_scale, link.time_gap[0] / time_scale,
                             link.time_gap[1] / time_scale, 2)
        link_rows.append((link.first, link.second, "time", int(row[0])))

    # ---- objective --------------------------------------------------------------------------
    mayer = ca.SX(problem.mayer_function(endpoints)) if problem.mayer_function is not None else ca.SX(0)
    lagrange_list = [ca.SX(lagrange_total[p.name]) for p in problem.phases]
    w = ca.vertcat(*variables.expressions)
    objective_physical = mayer + sum(lagrange_list, ca.SX(0))
    x0 = np.concatenate(guess_parts)
    lbx, ubx = np.concatenate(variables.lower), np.concatenate(variables.upper)
    x0 = np.clip(x0, lbx, ubx)
    parameter_values = np.array([rp.value for rp in problem.runtime_parameters], dtype=float)
    objective_parts = ca.Function("objective_parts", [w, runtime_symbols], [mayer, ca.vertcat(*lagrange_list)])
    objective_scale = options.objective_scale or problem.objective_scale
    if objective_scale is None:
        value = float(ca.sum1(ca.vertcat(*objective_parts(x0, parameter_values))))
        objective_scale = abs(value) if math.isfinite(value) and abs(value) > 1e-6 else 1.0
    f = problem.sign * objective_physical / objective_scale
    g = ca.vertcat(*constraints.expressions) if constraints.expressions else ca.SX(0, 1)

    trajectory_outputs = []
    for phase in problem.phases:
        symbols = phase_symbols[phase.name]
        trajectory_outputs += [symbols["t0"], symbols["tf"], symbols["X"], symbols["U"]]
    trajectory = ca.Function("trajectory", [w, runtime_symbols], trajectory_outputs)
    mayer_gradient = ca.Function("mayer_gradient", [w, runtime_symbols],
                                 [ca.gradient(problem.sign * mayer / objective_scale, w)])

    return TranscribedProblem(
        problem=problem, mesh=mesh, options=options,
        nlp={"x": w, "f": f, "g": g, "p": runtime_symbols},
        lbx=lbx, ubx=ubx, lbg=np.concatenate(constraints.lower) if constraints.lower else np.zeros(0),
        ubg=np.concatenate(constraints.upper) if constraints.upper else np.zeros(0), x0=x0,
        parameter_values=parameter_values, w_scale=np.concatenate(scale_parts), w_shift=np.concatenate(shift_parts),
        layouts=layouts, static_index=static_index, runtime_index=runtime_index, boundary_rows=boundary_rows,
        link_rows=link_rows, objective_scale=float(objective_scale), trajectory=trajectory,
        objective_parts=objective_parts, mayer_gradient=mayer_gradient, dynamics=dynamics_functions,
        lagrange=lagrange_functions, path_functions=path_functions,
        build_time_s=time.perf_counter() - started,
        row_kinds=np.concatenate(row_kind_parts) if row_kind_parts else np.zeros(0, dtype=int),
    )


def _phase_functions(phase: Phase, n_parameters: int, parameter_names: list[str]):
    """CasADi Functions (t, x, u, p_all) -> ẋ / L / path values for one phase, from the user callables."""
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", len(phase.states))
    u = ca.SX.sym("u", len(phase.controls))
    p = ca.SX.sym("p", n_parameters)
    xs = Values({n: x[i] for i, n in enumerate(phase.state_names)})
    us = Values({n: u[i] for i, n in enumerate(phase.control_names)})
    ps = Values({n: p[i] for i, n in enumerate(parameter_names)})
    derivatives = phase.dynamics_function(t, xs, us, ps)
    missing = set(phase.state_names) - set(derivatives)
    extra = set(derivatives) - set(phase.state_names)
    if missing or extra:
        raise ValueError(f"phase {phase.name}: dynamics must return exactly the states; "
                         f"missing {sorted(missing)}, unknown {sorted(extra)}")
    xdot = ca.vertcat(*[ca.SX(derivatives[n]) for n in phase.state_names])
    f_dynamics = ca.Function(f"{phase.name}_dynamics", [t, x, u, p], [xdot], ["t", "x", "u", "p"], ["xdot"])
    f_lagrange = None
    if phase.lagrange_function is not None:
        f_lagrange = ca.Function(f"{phase.name}_lagrange", [t, x, u, p], [ca.SX(phase.lagrange_function(t, xs, us, ps))])
    f_path = None
    if phase.path_constraints:
        values = ca.vertcat(*[ca.SX(c.function(t, xs, us, ps)) for c in phase.path_constraints])
        f_path = ca.Function(f"{phase.name}_path", [t, x, u, p], [values])
    return f_dynamics, f_lagrange, f_path


def _check_second_order(phase: Phase, d2_pairs, f_dynamics: ca.Function, n_parameters: int) -> None:
    """The D² method is only valid if d(position)/dt is exactly the velocity state; verify it at
    random points rather than trusting the declaration."""
    if not d2_pairs:
        return
    rng = np.random.default_rng(0)
    names = phase.state_names
    for _ in range(3):
        args = (rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0, len(names)),
                rng.uniform(0.1, 1.0, len(phase.controls)), rng.uniform(0.1, 1.0, n_parameters))
        xdot = np.asarray(f_dynamics(*args)).ravel()
        for position, velocity in d2_pairs:
            if abs(xdot[names.index(position)] - args[1][names.index(velocity)]) > 1e-12:
                raise ValueError(f"phase {phase.name}: D² needs d({position})/dt == {velocity}")
