"""IPOPT built once, solved many times: cold and warm solver instances, bound/parameter updates,
per-solve iteration and wall-time limits, structured results.

Why two nlpsol instances: IPOPT options are fixed when an nlpsol is created, and the warm-start options
that make re-solves fast (``warm_start_init_point yes``, ``mu_init 1e-7``, all pushes 1e-9; see
``shared/notes/casadi-ipopt-baseline.md`` §3) hurt a cold start. The expensive part of building, the
derivative functions (∇f, ∂g/∂x, ∇²L), is generated once by the cold instance and handed to the warm one.

Per-solve limits use an IPOPT iteration callback (checked once per iteration), since IPOPT's own
``max_iter``/``max_wall_time`` cannot change after creation. A limit hit returns the current iterate
with status MAX_ITER or TIME_LIMIT. The callback is not a cost worth removing: on the 24-point guidance
NLP (316 variables) a Python callback receiving every iterate vector, one receiving nothing and none at
all (IPOPT's ``max_wall_time`` instead) all measured 11.4 ms/iteration within 1 % (bench_core ``callback``).

A **soft deadline** (``feasible_after``) lets a real-time solve end early with a usable plan: once that
much wall time has passed, every iteration checks the iterate's constraint violation (scaled NLP,
bounds included) and stops at the first one within ``feasibility_tol``, status FEASIBLE — a flyable,
not yet optimal, trajectory instead of a TIME_LIMIT fallback at the hard limit.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping

import casadi as ca
import numpy as np

from ps_guidance.lgl import lgl_basis
from ps_guidance.solve.costates import apply_closure
from ps_guidance.solve.solution import Guess, NLPVectors, PhaseSolution, Segment, Solution
from ps_guidance.solve.status import SolveStatus, status_from_ipopt
from ps_guidance.transcription import TranscribedProblem


@dataclass(frozen=True)
class SolverOptions:
    """Cold-start IPOPT settings. ``ipopt`` adds or overrides raw IPOPT options."""

    tol: float = 1e-8
    acceptable_tol: float = 1e-6
    acceptable_iter: int = 15
    max_iter: int = 3000
    linear_solver: str = "mumps"
    # MUMPS ordering: 0 AMD (default here), 5 METIS, 6 QAMD, 7 auto (IPOPT default). AMD gave
    # 26 instead of 42 iterations on COPS Goddard N = 40 and avoids the METIS blow-up at N = 80
    # (baseline note §2); None leaves IPOPT's choice.
    mumps_pivot_order: int | None = 0
    print_level: int = 0
    ipopt: Mapping[str, object] = field(default_factory=dict)
    # ∇²L, ∂g/∂x and ∇f compiled to C (``solve/compiled.py``, cached on disk) instead of CasADi's virtual machine:
    # same iterates, ~2x less CPU per iteration on the boost NLP; the first build of an NLP compiles (~2 min).
    compiled_derivatives: bool = False

    def to_casadi(self) -> dict:
        options = {
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.print_level": self.print_level,
            "ipopt.tol": self.tol,
            "ipopt.acceptable_tol": self.acceptable_tol,
            "ipopt.acceptable_iter": self.acceptable_iter,
            "ipopt.max_iter": self.max_iter,
            "ipopt.linear_solver": self.linear_solver,
        }
        if self.mumps_pivot_order is not None:
            options["ipopt.mumps_pivot_order"] = self.mumps_pivot_order
        options.update({k if k.startswith("ipopt.") else f"ipopt.{k}": v for k, v in self.ipopt.items()})
        return options


@dataclass(frozen=True)
class WarmStartOptions:
    """Warm-start IPOPT settings (baseline note §3). ``early_exit`` adds tol 1e-6, acceptable_tol 1e-4,
    acceptable_iter 1: the real-time setting (moves J by ~1e-5 on Goddard/orbit raising)."""

    mu_init: float = 1e-7
    push: float = 1e-9
    early_exit: bool = False
    tol: float = 1e-8
    ipopt: Mapping[str, object] = field(default_factory=dict)

    @classmethod
    def real_time(cls) -> "WarmStartOptions":
        return cls(early_exit=True)

    def to_casadi(self, base: SolverOptions) -> dict:
        options = base.to_casadi()
        options.update({
            "ipopt.warm_start_init_point": "yes",
            "ipopt.mu_init": self.mu_init,
            "ipopt.warm_start_bound_push": self.push,
            "ipopt.warm_start_bound_frac": self.push,
            "ipopt.warm_start_slack_bound_push": self.push,
            "ipopt.warm_start_slack_bound_frac": self.push,
            "ipopt.warm_start_mult_bound_push": self.push,
            "ipopt.tol": self.tol,
        })
        if self.early_exit:
            options.update({"ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 1})
        options.update({k if k.startswith("ipopt.") else f"ipopt.{k}": v for k, v in self.ipopt.items()})
        return options


class _ZeroDefault(dict):
    """Dual densities by row name; a missing row reads as zeros shaped like the others."""

    def __init__(self, densities):
        super().__init__(densities)
        self._like = next(iter(densities.values())) if densities else np.zeros(0)

    def __missing__(self, key):
        return np.zeros_like(np.asarray(self._like, dtype=float))


class _LimitCallback(ca.Callback):
    """IPOPT iteration callback enforcing per-solve iteration and wall-time limits."""

    def __init__(self, n_x: int, n_g: int, n_p: int):
        ca.Callback.__init__(self)
        self._sizes = {"x": n_x, "f": 1, "g": n_g, "lam_x": n_x, "lam_g": n_g, "lam_p": n_p, "p": n_p}
        self.max_iter: int | None = None
        self.deadline: float | None = None
        self.soft_deadline: float | None = None
        self.feasibility_tol = 0.0
        self.calls = 0
        self.stop_reason: SolveStatus | None = None
        self.last_violation = math.nan
        self.keep_least_violating = False
        self.least_violating: tuple | None = None    # (violation, x, g, lam_x, lam_g) of the best iterate so far (DM)
        self.stop_before_overrun = False
        self.last_tick = 0.0
        self.clock = time.perf_counter
        # The violation of an iterate, evaluated on the DMs IPOPT hands over: converting x and g to numpy
        # went through Python lists and cost ~0.35 ms per iteration in flight (~4 % of a boost iteration,
        # session 22); this is the same max of the same differences. The second output, the sum of the
        # entries, is not finite when an entry is not (CasADi's fmax would skip a NaN; MX folds z * 0 to 0).
        x, g = ca.MX.sym("x", n_x), ca.MX.sym("g", n_g)
        lower, upper = ca.MX.sym("lower", n_x + n_g), ca.MX.sym("upper", n_x + n_g)
        z = ca.vertcat(x, g)
        worst = ca.fmax(ca.mmax(ca.fmax(lower - z, z - upper)), 0.0) if n_x + n_g else ca.MX(0.0)
        self._violation_function = ca.Function("iterate_violation", [x, g, lower, upper],
                                               [worst, ca.sum1(z) if n_x + n_g else ca.MX(0.0)])
        self._bound_vectors: tuple | None = None
        self.construct("iteration_limits", {})

    def reset(self, max_iter: int | None, max_wall_time: float | None, feasible_after: float | None = None,
              feasibility_tol: float = 1e-6, bounds=None, clock=time.perf_counter,
              keep_least_violating: bool = False, stop_before_overrun: bool = False) -> None:
        self.clock = clock
        self.keep_least_violating = keep_least_violating
        self.least_violating = None
        self.stop_before_overrun = stop_before_overrun
        now = clock()
        self.last_tick = now
        self.max_iter = max_iter
        self.deadline = None if max_wall_time is None else now + max_wall_time
        self.soft_deadline = None if feasible_after is None else now + feasible_after
        self.feasibility_tol = feasibility_tol
        self._bound_vectors = None if bounds is None else (
            ca.DM(np.concatenate([bounds[0], bounds[2]])), ca.DM(np.concatenate([bounds[1], bounds[3]])))
        self.calls = 0
        self.stop_reason = None
        self.last_violation = math.nan

    def _violation(self, arg) -> float:
        """max(0, bound and constraint violations) of the iterate; Inf when an entry is not finite (never the
        least-violating iterate, never feasible)."""
        worst, total = self._violation_function(arg[0], arg[2], *self._bound_vectors)
        return float(worst) if math.isfinite(float(total)) else math.inf

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self._sizes.get(ca.nlpsol_out(i), 0), 1)

    def eval(self, arg):
        # Called at iteration 0 too, so ``calls - 1`` iterations are complete.
        self.calls += 1
        if self.max_iter is not None and self.calls - 1 >= self.max_iter:
            self.stop_reason = SolveStatus.MAX_ITER
            return [1]
        now = self.clock()
        step, self.last_tick = now - self.last_tick, now      # the iteration just completed, on the same clock
        violation = None
        if self.keep_least_violating:
            violation = self._violation(arg)
            if self.least_violating is None or violation < self.least_violating[0]:
                # the DMs CasADi passes are fresh objects per call (not reused buffers): kept as they are and
                # converted once, if the solve stops at its limit, instead of four copies per improving iterate
                self.least_violating = (violation, arg[0], arg[2], arg[3], arg[4])
        if self.soft_deadline is not None and now >= self.soft_deadline and self.calls > 1:
            # past the soft deadline: the first iterate that meets the constraints is a flyable plan
            self.last_violation = self._violation(arg) if violation is None else violation
            if self.last_violation <= self.feasibility_tol:
                self.stop_reason = SolveStatus.FEASIBLE
                return [1]
        if self.deadline is not None and (now >= self.deadline
                                          or (self.stop_before_overrun and now + step >= self.deadline)):
            self.stop_reason = SolveStatus.TIME_LIMIT
            return [1]
        return [0]


class Solver:
    """A transcribed problem with its IPOPT instances, built once.

    Typical real-time use::

        solver = Solver(transcribe(problem, mesh))
        plan = solver.solve()                                  # cold
        solver.fix_initial_state("ascent", measured_state)     # lbx = ubx on the first node
        solver.set_time("ascent", t0=now)
        plan = solver.solve(plan, max_wall_time=0.05)          # primal-dual warm start
    """

    def __init__(self, transcribed: TranscribedProblem, options: SolverOptions | None = None,
                 warm_options: WarmStartOptions | None = None, recovery_options: WarmStartOptions | None = None):
        """``recovery_options``: a second warm instance, used by ``solve(recovery=True)`` (e.g. a higher initial
        barrier, cheaper and more robust, for the re-solve after one that failed); None: none is built."""
        started = time.perf_counter()
        self.transcribed = transcribed
        self.options = options or SolverOptions()
        self.warm_options = warm_options or WarmStartOptions()
        tp = transcribed
        self._callback = _LimitCallback(tp.n_variables, tp.n_constraints, tp.nlp["p"].numel())
        cold = self.options.to_casadi()
        cold["iteration_callback"] = self._callback
        self._cold = ca.nlpsol(f"{tp.problem.name}_cold", "ipopt", tp.nlp, cold)
        shared = {name: self._cold.get_function(f"nlp_{name}") for name in ("hess_l", "jac_g", "grad_f")}
        warm_nlp, warm_extra = tp.nlp, {}
        self.derivatives = "virtual machine"     # or "compiled"
        self.compiled_libraries: dict[str, str] = {}
        self.compile_time_s = 0.0                 # this build's compiling (0 when every library was cached)
        if self.options.compiled_derivatives:
            nlp = tp.nlp
            shared["fg"] = ca.Function("nlp_fg", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]], ["x", "p"], ["f", "g"])
            shared = self._compiled(shared)
            if self.derivatives == "compiled":
                cold.update({"hess_lag": shared["hess_l"], "jac_g": shared["jac_g"], "grad_f": shared["grad_f"]})
                self._cold = ca.nlpsol(f"{tp.problem.name}_cold", "ipopt", tp.nlp, cold)
                # the warm instances evaluate f and g compiled too (IPOPT calls g once per iterate: 0.3 ms of
                # ~9 ms per iteration through the virtual machine on the boost NLP, session 21; the iterates are
                # the same to the bit). A compiled NLP has no derivatives of its own, so CasADi must not build
                # its gradient function (only used for lam_p, which the guidance never reads).
                warm_nlp, warm_extra = shared["fg"], {"no_nlp_grad": True, "calc_lam_p": False}
        warm = self.warm_options.to_casadi(self.options)
        warm.update({"iteration_callback": self._callback, "hess_lag": shared["hess_l"],
                     "jac_g": shared["jac_g"], "grad_f": shared["grad_f"]})
        warm.update(warm_extra)
        self._warm = ca.nlpsol(f"{tp.problem.name}_warm", "ipopt", warm_nlp, warm)
        self.recovery_options = recovery_options
        self._recovery = None
        if recovery_options is not None:
            recovery = recovery_options.to_casadi(self.options)
            recovery.update({"iteration_callback": self._callback, "hess_lag": shared["hess_l"],
                             "jac_g": shared["jac_g"], "grad_f": shared["grad_f"], **warm_extra})
            self._recovery = ca.nlpsol(f"{tp.problem.name}_recovery", "ipopt", warm_nlp, recovery)
        self._jac_g = shared["jac_g"]
        # kept to rebuild the warm instances with a shifted Hessian (shift_warm_hessian)
        self._hess_l = shared["hess_l"]
        self._warm_nlp = warm_nlp
        self._warm_casadi = warm
        self._recovery_casadi = recovery if recovery_options is not None else None
        self.warm_hessian_shift: dict[tuple[str, str], float] = {}
        if warm_nlp is not tp.nlp:          # the compiled f, g: the slack lift's g too
            self._g_function = lambda x, p, fg=warm_nlp: fg(x, p)[1]
        else:
            self._g_function = self._cold.get_function("nlp_g")
        self.nlpsol_build_time_s = time.perf_counter() - started
        self._slack_lifts: list[tuple[np.ndarray, np.ndarray, float, float, float]] = []
        self.reset_bounds()

    def add_slack_lift(self, phase: str, path: str, slack: str) -> None:
        """Before every solve, set the control ``slack`` of ``phase`` at each node to the least value (≥ its lower
        bound) that satisfies the path constraint ``path`` at the starting point, which must read
        h(x, u, p) − slack ≤ upper (an exact-penalty relaxation).

        Why: a warm start carries the previous solution's slack. When the fixed first node or a changed parameter
        puts h above its limit, the starting point violates those rows by the whole excess, and IPOPT has to find
        the slack itself. With the slack lifted those rows start feasible, and the rest of the start is unchanged.
        Replayed from the same starts on 162 q-bucket re-solves of two timed dispersed flights (session 19,
        docs/realtime.md), the mean iterations went from 19.4 to 16.2 and the 90th percentile from 39 to 30."""
        layout = self.transcribed.layouts.get(phase)
        if layout is None:
            raise ValueError(f"slack lift: no phase {phase!r} (phases: {', '.join(self.transcribed.layouts)})")
        if path not in layout.path_names or slack not in layout.control_names:
            raise ValueError(f"slack lift: phase {phase!r} has no path constraint {path!r} or no control {slack!r} "
                             f"(path constraints: {', '.join(layout.path_names) or 'none'}; controls: "
                             f"{', '.join(layout.control_names)})")
        j, k = layout.path_names.index(path), layout.control_names.index(slack)
        self._slack_lifts.append((layout.path_rows[:, j].copy(), layout.control_index[:, k].copy(),
                                  float(layout.path_scale[j]), float(layout.control_scale[k]),
                                  float(layout.control_shift[k])))

    def shift_warm_hessian(self, shifts: Mapping[tuple[str, str], float]) -> None:
        """The warm and recovery instances step with the Lagrangian Hessian plus σ·w on the diagonal of each
        ``(phase, control)``'s NLP variables (scaled; σ is IPOPT's objective factor), w = ``shifts[(phase,
        control)]``; the cold instance keeps the exact Hessian. Replaces any earlier shift.

        Only the steps change: IPOPT's optimality test uses the exact gradients and constraints, so a solve
        still stops at a KKT point of the same NLP to its tolerances. Why: a warm start whose attitude
        duals came from a shifted horizon can have negative curvature along the attitude controls (the
        ascent's long q-bucket re-solves, session 22: reduced-Hessian eigenvalues down to −0.85, all on the
        near-term segment's quaternions); IPOPT then adds a large δ·I to every variable, iteration after
        iteration, and crawls. A fixed small shift on those controls alone keeps the rest of the Newton step."""
        tp = self.transcribed
        diagonal = np.zeros(tp.n_variables)
        for (phase, control), weight in shifts.items():
            layout = tp.layouts.get(phase)
            if layout is None or control not in layout.control_names:
                raise ValueError(f"Hessian shift: phase {phase!r} has no control {control!r}")
            if not (math.isfinite(weight) and weight >= 0.0):
                raise ValueError(f"Hessian shift of {phase}.{control} must be finite and >= 0, not {weight!r}")
            diagonal[layout.control_index[:, layout.control_names.index(control)]] += weight
        hessian = self._hess_l
        if np.any(diagonal):
            x, p = ca.MX.sym("x", tp.n_variables), ca.MX.sym("p", tp.nlp["p"].numel())
            lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", tp.n_constraints)
            shift = ca.DM(ca.Sparsity.diag(tp.n_variables), diagonal)
            hessian = ca.Function("nlp_hess_l_shifted", [x, p, lam_f, lam_g],
                                  [self._hess_l(x, p, lam_f, lam_g) + lam_f * shift],
                                  ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
        name = tp.problem.name
        self._warm = ca.nlpsol(f"{name}_warm", "ipopt", self._warm_nlp, dict(self._warm_casadi, hess_lag=hessian))
        if self._recovery_casadi is not None:
            self._recovery = ca.nlpsol(f"{name}_recovery", "ipopt", self._warm_nlp,
                                       dict(self._recovery_casadi, hess_lag=hessian))
        self.warm_hessian_shift = {key: float(w) for key, w in shifts.items()}

    def _lift_slacks(self, x0: np.ndarray) -> np.ndarray:
        """``x0`` with the registered slacks (:meth:`add_slack_lift`) at their least feasible values."""
        x0 = np.array(x0, dtype=float)
        g = np.asarray(self._g_function(x0, self.parameter_values)).ravel()
        for rows, columns, path_scale, slack_scale, slack_shift in self._slack_lifts:
            # row = (h − s) / path_scale; s = shift + scale w: the excess e (row units) needs s + e path_scale
            excess = g[rows] - self.ubg[rows]
            slack = slack_shift + slack_scale * x0[columns] + excess * path_scale
            w = (slack - slack_shift) / slack_scale
            w = np.where(np.isfinite(w), w, x0[columns])     # a row IPOPT cannot evaluate either: left alone
            x0[columns] = np.clip(w, self.lbx[columns], self.ubx[columns])
        return x0

    def _compiled(self, functions: dict) -> dict:
        """``functions`` compiled (``solve/compiled.py``); without a C compiler, or if a compile fails, the same
        ones and a RuntimeWarning."""
        import warnings
        from ps_guidance.solve.compiled import CompilerUnavailable, compile_functions
        try:
            built = compile_functions(functions, progress=lambda line: print(f"[ps_guidance] {line}", flush=True))
        except (CompilerUnavailable, RuntimeError, OSError) as error:
            # a guidance that cannot compile still flies: the same NLP, evaluated more slowly
            warnings.warn(f"{self.transcribed.problem.name}: compiled derivatives requested, {error}; "
                          "using CasADi's virtual machine", RuntimeWarning, stacklevel=3)
            return functions
        self.derivatives = "compiled"
        self.compiled_libraries = {name: str(entry.library) for name, entry in built.items()}
        self.compile_time_s = max((entry.compile_time_s for entry in built.values()), default=0.0)
        return {name: entry.function for name, entry in built.items()}

    @property
    def build_time_s(self) -> float:
        """Transcription (Python + SX graph) plus both nlpsol instances."""
        return self.transcribed.build_time_s + self.nlpsol_build_time_s

    # ---- bounds and parameters (changed between solves, nothing rebuilt) -----------------------
    def reset_bounds(self) -> None:
        """Back to the bounds and parameter values the problem was built with."""
        tp = self.transcribed
        self.lbx, self.ubx = tp.lbx.copy(), tp.ubx.copy()
        self.lbg, self.ubg = tp.lbg.copy(), tp.ubg.copy()
        self.parameter_values = tp.parameter_values.copy()

    def _state_slot(self, phase: str, name: str, node: int):
        """('x', index, scale, shift) or ('g', row, scale, shift) holding a state's node value."""
        layout = self.transcribed.layouts[phase]
        j = layout.state_names.index(name)
        scale, shift = layout.state_scale[j], layout.state_shift[j]
        column = layout.state_index[node, j]
        if column >= 0:
            return "x", int(column), scale, shift
        return "g", int(layout.d2_velocity_rows[name][node]), scale, shift

    def set_state_bounds(self, phase: str, name: str, lower: float, upper: float, *, where: str = "all") -> None:
        """Bounds of a state at ``where`` = "initial", "final", "interior" or "all" nodes."""
        n_nodes = self.transcribed.layouts[phase].mesh.n_state_nodes
        nodes = {"initial": [0], "final": [n_nodes - 1], "interior": range(1, n_nodes - 1),
                 "all": range(n_nodes)}[where]
        for node in nodes:
            kind, index, scale, shift = self._state_slot(phase, name, node)
            low, up = (self.lbx, self.ubx) if kind == "x" else (self.lbg, self.ubg)
            low[index], up[index] = (lower - shift) / scale, (upper - shift) / scale

    def set_control_bounds(self, phase: str, name: str, lower: float, upper: float, *, where: str = "all") -> None:
        """Bounds of a control at ``where`` = "initial", "final", "interior" or "all" control nodes
        (e.g. hold the first command at the value being flown)."""
        layout = self.transcribed.layouts[phase]
        j = layout.control_names.index(name)
        n_nodes = layout.n_control_nodes
        nodes = {"initial": [0], "final": [n_nodes - 1], "interior": range(1, n_nodes - 1),
                 "all": range(n_nodes)}[where]
        for node in nodes:
            index = int(layout.control_index[node, j])
            self.lbx[index] = (lower - layout.control_shift[j]) / layout.control_scale[j]
            self.ubx[index] = (upper - layout.control_shift[j]) / layout.control_scale[j]

    def fix_initial_state(self, phase: str, values: Mapping[str, float]) -> None:
        """x(t0) = values through lbx = ubx (IPOPT removes fixed variables: no rebuild, no extra rows)."""
        for name, value in values.items():
            self.set_state_bounds(phase, name, float(value), float(value), where="initial")

    def set_time(self, phase: str, *, t0=None, tf=None) -> None:
        """Fix (float) or bound ((lower, upper)) the phase's initial and/or final time."""
        layout = self.transcribed.layouts[phase]
        for spec, index in ((t0, layout.t0_index), (tf, layout.tf_index)):
            if spec is None:
                continue
            lower, upper = (spec, spec) if np.isscalar(spec) else spec
            self.lbx[index], self.ubx[index] = lower / layout.time_scale, upper / layout.time_scale

    def set_parameter(self, name: str, value: float) -> None:
        """Set a runtime parameter for the next solves."""
        self.parameter_values[self.transcribed.runtime_index[name]] = float(value)

    def set_static_parameter_bounds(self, name: str, lower: float, upper: float) -> None:
        """Bounds of a static (optimised) parameter, in physical units (equal bounds hold it)."""
        tp = self.transcribed
        index = tp.static_index[name]
        self.lbx[index] = (lower - tp.w_shift[index]) / tp.w_scale[index]
        self.ubx[index] = (upper - tp.w_shift[index]) / tp.w_scale[index]

    def set_boundary_bounds(self, name: str, lower: float, upper: float) -> None:
        """Change a boundary constraint's bounds (e.g. a target), in physical units."""
        tp = self.transcribed
        constraint = next(c for c in tp.problem.boundary_constraints if c.name == name)
        scale = constraint.resolved_scale()
        row = tp.boundary_rows[name]
        self.lbg[row], self.ubg[row] = lower / scale, upper / scale

    # ---- solving -------------------------------------------------------------------------------
    def solve(self, guess: Solution | Guess | None = None, *, warm: bool | None = None,
              max_iter: int | None = None, max_wall_time: float | None = None,
              feasible_after: float | None = None, feasibility_tol: float = 1e-6,
              clock=None, costates: bool = True, recovery: bool = False,
              least_violating_at_limit: bool = False, stop_before_overrun: bool = False) -> Solution:
        """Solve with the current bounds/parameters.

        guess : None (the problem's own guess), a previous :class:`Solution` (same NLP: its raw
            primal and dual vectors are reused as they are; other mesh: resampled), or a :class:`Guess`.
        warm : use the warm-start instance with primal+dual values (default: whenever duals exist).
        max_iter, max_wall_time : per-solve limits (seconds, checked each iteration).
        feasible_after, feasibility_tol : soft deadline [s]: after it, stop at the first iterate whose
            scaled constraint violation (bounds included) is within ``feasibility_tol`` (status FEASIBLE).
        clock : the clock both time limits are measured on (default ``time.perf_counter``, wall; a bench on a
            shared machine may pass ``time.thread_time``).
        costates : compute costates with the closure step and the Hamiltonian (skip in tight loops).
        recovery : a warm solve runs on the recovery instance (``recovery_options``), if one was built.
        least_violating_at_limit : a solve stopped by ``max_wall_time`` returns its least-violating iterate
            (primal and dual) instead of the last one. Why: IPOPT's violation is not monotone (in session 12's
            timed flights the last iterate was often not the least-violating one), and a real-time caller may
            fly the stopped iterate (``EngineConfig.deadline_feasibility_tol``).
        stop_before_overrun : ``max_wall_time`` also stops a solve whose next iteration, if it takes as long as
            the last one, would end past it. Why: the limit is checked between iterations, so a solve otherwise
            returns up to one iteration late (30-60 ms in hard real-time cycles, session 12).
        """
        tp = self.transcribed
        x0, lam_x0, lam_g0 = tp.x0, None, None
        if isinstance(guess, Solution) and guess.nlp.layout_key == tp.layout_key:
            x0, lam_x0, lam_g0 = guess.nlp.x, guess.nlp.lam_x, guess.nlp.lam_g
        elif guess is not None:
            if isinstance(guess, Solution):
                guess = guess.resample(tp.mesh)
            x0, lam_x0, lam_g0 = pack_guess(tp, guess, bounds=(self.lbx, self.ubx))
        if self._slack_lifts:
            x0 = self._lift_slacks(x0)
        use_warm = (lam_g0 is not None) if warm is None else bool(warm and lam_g0 is not None)
        arguments = dict(x0=x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg, p=self.parameter_values)
        if use_warm:
            arguments.update(lam_x0=lam_x0, lam_g0=lam_g0)
        solver = self._warm if use_warm else self._cold
        if use_warm and recovery and self._recovery is not None:
            solver = self._recovery
        self._callback.reset(max_iter, max_wall_time, feasible_after, feasibility_tol,
                             (self.lbx, self.ubx, self.lbg, self.ubg), clock or time.perf_counter,
                             keep_least_violating=least_violating_at_limit, stop_before_overrun=stop_before_overrun)
        started = time.perf_counter()
        result = solver(**arguments)
        elapsed = time.perf_counter() - started
        stats = solver.stats()
        best = self._callback.least_violating      # the last iterate is among those tracked: replacing is safe
        if least_violating_at_limit and best is not None and self._callback.stop_reason is SolveStatus.TIME_LIMIT:
            result = dict(result, x=best[1], g=best[2], lam_x=best[3], lam_g=best[4])
        return self._extract(result, stats, elapsed, use_warm, costates)

    def _extract(self, result, stats, elapsed: float, warm: bool, costates: bool) -> Solution:
        tp = self.transcribed
        problem = tp.problem
        x = np.asarray(result["x"]).ravel()
        lam_x = np.asarray(result["lam_x"]).ravel()
        lam_g = np.asarray(result["lam_g"]).ravel()
        g = np.asarray(result["g"]).ravel()
        p = self.parameter_values.copy()
        status = status_from_ipopt(stats["return_status"], self._callback.stop_reason)
        iterations = int(stats.get("iter_count", max(self._callback.calls - 1, 0)))

        mayer, lagrange = tp.objective_parts(x, p)
        objective = float(mayer) + float(np.sum(np.asarray(lagrange)))
        defect_mask = tp.row_kinds == 0
        max_defect = float(np.max(np.abs(g[defect_mask]))) if np.any(defect_mask) else 0.0
        violation = 0.0
        if g.size:
            violation = max(violation, float(np.max(np.maximum(self.lbg - g, g - self.ubg).clip(min=0.0))))
        violation = max(violation, float(np.max(np.maximum(self.lbx - x, x - self.ubx).clip(min=0.0))))

        lam_g_costate = lam_g
        if costates and status.success:
            lam_g_costate, _ = apply_closure(tp, x, p, lam_x, lam_g, self._jac_g,
                                             bounds=(self.lbx, self.ubx, self.lbg, self.ubg))

        trajectory = tp.trajectory(x, p)
        p_all = tp.parameter_vector_all(x, p)
        phases = []
        for number, phase in enumerate(problem.phases):
            t0, tf, X, U = (np.asarray(v) for v in trajectory[4 * number:4 * number + 4])
            phases.append(_phase_solution(tp, phase, t0.item(), tf.item(), X, U, x, lam_x, lam_g,
                                          lam_g_costate, p_all, costates))
        static = {name: float(tp.w_shift[i] + tp.w_scale[i] * x[i]) for name, i in tp.static_index.items()}
        runtime = {rp.name: float(p[i]) for i, rp in enumerate(problem.runtime_parameters)}
        multipliers = {name: float(lam_g[row]) for name, row in tp.boundary_rows.items()}
        multipliers.update({f"link:{a}->{b}:{name}": float(lam_g[row]) for a, b, name, row in tp.link_rows})
        return Solution(
            problem_name=problem.name, status=status, return_status=stats["return_status"],
            objective=objective, iterations=iterations, solve_time_s=elapsed, max_defect=max_defect,
            max_violation=violation, warm_started=warm, phases=tuple(phases), static_parameters=static,
            runtime_parameters=runtime, boundary_multipliers=multipliers,
            nlp=NLPVectors(x=x, lam_x=lam_x, lam_g=lam_g, g=g, layout_key=tp.layout_key), mesh=tp.mesh)


def _quadrature_weights(layout, duration: float):
    """h_k w_i on the collocation grid, and its sums on the distinct state nodes and control nodes
    (a shared knot node carries both segments' weights)."""
    mesh = layout.mesh
    collocation = np.concatenate([
        0.5 * (mesh.breaks[k + 1] - mesh.breaks[k]) * duration * lgl_basis(n).weights
        for k, n in enumerate(mesh.points)])
    state_nodes = np.zeros(mesh.n_state_nodes)
    np.add.at(state_nodes, mesh.state_node_of_collocation(), collocation)
    control_nodes = np.zeros(layout.n_control_nodes)
    np.add.at(control_nodes, layout.control_on_collocation, collocation)
    return collocation, state_nodes, control_nodes


def _phase_solution(tp, phase, t0, tf, X, U, x, lam_x, lam_g, lam_g_costate, p_all, costates) -> PhaseSolution:
    layout = tp.layouts[phase.name]
    mesh = layout.mesh
    sign, s_J = tp.problem.sign, tp.objective_scale
    on_state = mesh.state_node_of_collocation()
    on_control = layout.control_on_collocation
    time_grid = t0 + (tf - t0) * mesh.collocation_fractions
    states = {n: X[j, on_state] for j, n in enumerate(layout.state_names)}
    controls = {n: U[j, on_control] for j, n in enumerate(layout.control_names)}
    n_coll = time_grid.size
    segments, starts = [], np.concatenate([[0], np.cumsum(mesh.points)])
    for k, n in enumerate(mesh.points):
        segments.append(Segment(int(starts[k]), int(starts[k + 1]), int(n),
                                t0 + mesh.breaks[k] * (tf - t0), t0 + mesh.breaks[k + 1] * (tf - t0)))
    weights = np.concatenate([lgl_basis(n).weights for n in mesh.points])
    _, q_state, q_control = _quadrature_weights(layout, tf - t0)

    # Scaled costates per (segment, node): λ̃ = -ν / w.
    def scaled_costates(multipliers):
        out = {}
        for j, name in enumerate(layout.state_names):
            rows = np.concatenate([r[:, j] for r in layout.defect_rows])
            out[name] = np.where(rows >= 0, -multipliers[np.maximum(rows, 0)] / weights, np.nan)
        return out

    densities = {f"defect:{n}": np.nan_to_num(v) for n, v in scaled_costates(lam_g).items()}
    for j, name in enumerate(layout.path_names):
        densities[f"path:{name}"] = (lam_g[layout.path_rows[:, j]] / q_control)[on_control]
    for j, name in enumerate(layout.state_names):
        columns = layout.state_index[:, j]
        values = np.where(columns >= 0, lam_x[np.maximum(columns, 0)], 0.0) / q_state
        densities[f"bound:{name}"] = values[on_state]
    for j, name in enumerate(layout.control_names):
        densities[f"bound:{name}"] = (lam_x[layout.control_index[:, j]] / q_control)[on_control]

    costate_values, hamiltonian, path_multipliers = {}, np.full(n_coll, np.nan), {}
    if costates:
        scaled = scaled_costates(lam_g_costate)
        costate_values = {n: scaled[n] * s_J / layout.state_scale[j] for j, n in enumerate(layout.state_names)}
        Xc = np.vstack([states[n] for n in layout.state_names])
        Uc = np.vstack([controls[n] for n in layout.control_names]) if controls else np.zeros((0, n_coll))
        P = np.repeat(p_all.reshape(-1, 1), n_coll, axis=1)
        F = np.asarray(tp.dynamics[phase.name].map(n_coll)(time_grid.reshape(1, -1), Xc, Uc, P))
        L = (np.asarray(tp.lagrange[phase.name].map(n_coll)(time_grid.reshape(1, -1), Xc, Uc, P)).ravel()
             if tp.lagrange[phase.name] is not None else np.zeros(n_coll))
        Lam = np.vstack([costate_values[n] for n in layout.state_names])
        hamiltonian = sign * L + np.sum(Lam * F, axis=0)
        for j, name in enumerate(layout.path_names):
            path_multipliers[name] = (lam_g_costate[layout.path_rows[:, j]] * s_J
                                      / (layout.path_scale[j] * q_control))[on_control]
    units = {s.name: s.units for s in phase.states}
    units.update({c.name: c.units for c in phase.controls})
    return PhaseSolution(name=phase.name, t0=t0, tf=tf, time=time_grid, states=states, controls=controls,
                         costates=costate_values, hamiltonian=hamiltonian, path_multipliers=path_multipliers,
                         segments=tuple(segments), units=units, dual_densities=densities)


def pack_guess(tp: TranscribedProblem, guess: Guess, bounds: tuple[np.ndarray, np.ndarray] | None = None):
    """NLP vectors (x0, lam_x0, lam_g0) from a :class:`Guess` on ``tp``'s mesh. lam_* are None when the
    guess carries no dual densities. Multipliers are rebuilt from densities: defect ν = -λ̃ w,
    path and bound multipliers = density · h w (knots: both segments' weights).

    x0 is clipped to ``bounds`` (lbx, ubx), default the transcription's own. A :class:`Solver` passes its
    *current* bounds: after ``set_time``/``set_bounds`` they differ from the transcription's, and clipping to
    the stale ones moved guesses (a slew started at t0 > 1700 s lost its slew-time guess to tf ≤ 2298 s)."""
    x0 = tp.x0.copy()
    have_duals = all(pg.dual_densities for pg in guess.phases.values())
    lam_x0 = np.zeros(tp.n_variables) if have_duals else None
    lam_g0 = np.zeros(tp.n_constraints) if have_duals else None
    for name, layout in tp.layouts.items():
        pg = guess.phases[name]
        mesh = layout.mesh
        x0[layout.t0_index] = pg.t0 / layout.time_scale
        x0[layout.tf_index] = pg.tf / layout.time_scale
        first_entry = np.zeros(mesh.n_state_nodes, dtype=int)
        state_of = mesh.state_node_of_collocation()
        first_entry[state_of[::-1]] = np.arange(state_of.size)[::-1]
        control_first = np.zeros(layout.n_control_nodes, dtype=int)
        control_first[layout.control_on_collocation[::-1]] = np.arange(layout.control_on_collocation.size)[::-1]
        for j, state in enumerate(layout.state_names):
            columns = layout.state_index[:, j]
            valid = columns >= 0
            values = (pg.states[state][first_entry] - layout.state_shift[j]) / layout.state_scale[j]
            x0[columns[valid]] = values[valid]
        for j, control in enumerate(layout.control_names):
            x0[layout.control_index[:, j]] = ((pg.controls[control][control_first] - layout.control_shift[j])
                                              / layout.control_scale[j])
        if not have_duals:
            continue
        # a multiplier the guess lacks (its source phase had no such row: a plan shifted across a phase
        # boundary) starts at 0
        densities = _ZeroDefault(pg.dual_densities)
        weights = np.concatenate([lgl_basis(n).weights for n in mesh.points])
        _, q_state, q_control = _quadrature_weights(layout, pg.tf - pg.t0)
        for j, state in enumerate(layout.state_names):
            rows = np.concatenate([r[:, j] for r in layout.defect_rows])
            valid = rows >= 0
            lam_g0[rows[valid]] = -(densities[f"defect:{state}"] * weights)[valid]
            columns = layout.state_index[:, j]
            valid = columns >= 0
            lam_x0[columns[valid]] = (densities[f"bound:{state}"][first_entry] * q_state)[valid]
        for j, control in enumerate(layout.control_names):
            lam_x0[layout.control_index[:, j]] = densities[f"bound:{control}"][control_first] * q_control
        for j, path in enumerate(layout.path_names):
            lam_g0[layout.path_rows[:, j]] = densities[f"path:{path}"][control_first] * q_control
    for name, index in tp.static_index.items():
        if name in guess.static_parameters:
            x0[index] = (guess.static_parameters[name] - tp.w_shift[index]) / tp.w_scale[index]
    if have_duals and guess.boundary_multipliers:
        for name, row in tp.boundary_rows.items():
            lam_g0[row] = guess.boundary_multipliers.get(name, 0.0)
        for a, b, name, row in tp.link_rows:
            lam_g0[row] = guess.boundary_multipliers.get(f"link:{a}->{b}:{name}", 0.0)
    lower, upper = (tp.lbx, tp.ubx) if bounds is None else bounds
    return np.clip(x0, lower, upper), lam_x0, lam_g0
