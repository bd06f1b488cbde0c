"""What the guidance engine needs from a problem, and the time shift of a previous plan.

A :class:`GuidanceProblem` wraps one built :class:`~ps_guidance.solve.Solver` (the NLP is built once and
only its bounds change between cycles) and answers the questions the engine asks each cycle:

* which NLP state values a measured state means (``states_from_measurement``);
* how to set the horizon for a solve that starts at ``t0`` (``configure``): a **shrinking** horizon to
  insertion (launch: t0 moves, t_f stays free) or a **receding** fixed-length one (regulation: t_f = t0 + H);
* which phase times the shifted warm start lives on (``configure`` returns them);
* the command content of a solution: thrust and attitude at the nodes, the plan's thrust interpolant;
* how to predict the state a short time ahead with the guidance model (delay compensation), and the
  target condition for the terminal cutoff.

:func:`shifted_guess` moves a previous solution onto new phase times, primal values **and** dual densities,
evaluating the whole multi-phase plan (a new near-term phase that reaches into the old far phase reads the
old far phase, not a clamped end value).
"""
from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

from ps_guidance.solve import Guess, PhaseGuess, Solution, Solver

from .types import MeasuredState


def _nodal_linear(phase, names, t: np.ndarray) -> dict[str, np.ndarray]:
    """``names`` of ``phase`` at times ``t`` by linear interpolation of their node values (right-continuous
    at segment knots, where a control may jump; clamped to the phase)."""
    times = np.asarray(phase.time, dtype=float)
    keep = np.ones(times.size, dtype=bool)
    keep[:-1] = np.diff(times) > 1e-12           # a knot node appears twice: keep the later segment's value
    return {n: np.interp(t, times[keep], np.asarray(phase.controls[n], dtype=float)[keep]) for n in names}


def _evaluate_plan(solution: Solution, t: np.ndarray, what: str, controls: str = "lgl") -> dict[str, np.ndarray]:
    """States+controls (``what="values"``) or dual densities (``"densities"``) of a multi-phase solution at
    times ``t``: each time is read from the first phase whose [t0, tf] holds it; times past the end read the
    last phase (clamped there), times before the start the first phase. ``controls="linear"``: controls by
    linear interpolation of their node values instead of the segment polynomials (see :func:`shifted_guess`)."""
    phases = solution.phases
    owner = np.full(t.size, len(phases) - 1)
    for index in range(len(phases) - 1, -1, -1):
        owner[t <= phases[index].tf] = index
    out: dict[str, np.ndarray] = {}
    for index in np.unique(owner):
        phase = phases[index]
        mask = owner == index
        values = phase.interpolate(t[mask]) if what == "values" else phase.interpolate_densities(t[mask])
        if what == "values" and controls == "linear":
            values.update(_nodal_linear(phase, phase.controls, t[mask]))
        for name, array in values.items():
            # zeros where the owning phase lacks the variable (e.g. a q slack only the atmospheric phases have)
            out.setdefault(name, np.zeros(t.size))[mask] = array
    return out


def shifted_guess(solution: Solution, mesh, times: Mapping[str, tuple[float, float]],
                  names: Mapping[str, tuple[tuple[str, ...], tuple[str, ...]]] | None = None, *,
                  controls: str = "lgl") -> Guess:
    """The previous ``solution`` on phase times ``times`` (same phases and variable names), primal and dual.

    Used for every warm re-solve: the horizon has moved by one guidance period (and the near-term phase
    boundaries with it), so node i of the new NLP is a different time than node i of the old one; reusing
    the raw vectors would ask IPOPT to start from a trajectory displaced by one period.

    ``names`` = {phase: (state names, control names)} of the target NLP when its phases do not all carry the
    variables of ``solution``'s first phase (a variable no phase of ``solution`` has reads 0).

    ``controls``: "lgl" evaluates the controls' segment polynomials, like the states; "linear" interpolates
    their node values linearly. Why "linear" exists: a control polynomial is only pinned at its nodes, and
    through a non-smooth profile (thrust at its bound, then on the 4 g limit) a 16-point one swings between
    them. Read at the shifted nodes it gave the ascent's warm starts quaternion-norm errors of 0.15 and
    sensed-acceleration rows 35 % over their limit, which IPOPT then spent its first iterations repairing.
    """
    if controls not in ("lgl", "linear"):
        raise ValueError(f"controls must be 'lgl' or 'linear', not {controls!r}")
    phases = {}
    for name, (t0, tf) in times.items():
        state_names, control_names = (names[name] if names is not None else
                                      (solution.phases[0].state_names, solution.phases[0].control_names))
        t = t0 + (tf - t0) * mesh[name].collocation_fractions
        values = _evaluate_plan(solution, t, "values", controls)
        densities = _evaluate_plan(solution, t, "densities") if solution.phases[0].dual_densities else None
        zeros = np.zeros(t.size)
        phases[name] = PhaseGuess(float(t0), float(tf), {n: values.get(n, zeros) for n in state_names},
                                  {n: values.get(n, zeros) for n in control_names}, densities)
    return Guess(mesh, phases, dict(solution.static_parameters), dict(solution.boundary_multipliers))


class GuidanceProblem:
    """Base class of the engine's problem adapters (see the module docstring). Subclasses set the
    attributes below and implement the methods."""

    name: str
    solver: Solver
    phase_names: tuple[str, ...]
    state_names: tuple[str, ...]            # NLP state names, in MeasuredState order
    control_names: tuple[str, ...]          # controls exported in plan snapshots
    max_thrust: float
    horizon: str = "shrinking"              # only "shrinking" (to insertion): GuidanceEngine refuses others; the
                                            # receding fixed horizon is realtime.receding.RecedingHorizonEngine
    thrust_model_scale: float = 1.0         # delivered/nominal thrust the predictions assume (engine estimate)
    air_density_scale: float = 1.0          # flown/planned air density the NLP and predictions assume (estimate)
    air_q_factor: float = 1.0               # the wind's present effect on q (near-term q limit; estimate)

    # -- solve set-up ---------------------------------------------------------------------------------
    def states_from_measurement(self, state: MeasuredState) -> dict[str, float]:
        raise NotImplementedError

    def state_vector(self, state: MeasuredState) -> np.ndarray:
        """The measured state as the numpy vector :meth:`propagate` integrates."""
        raise NotImplementedError

    def measurement_from_vector(self, template: MeasuredState, t: float, x: np.ndarray) -> MeasuredState:
        raise NotImplementedError

    def initial_guess(self):
        """Guess of the cold (pre-flight) solve: a Solution, a Guess or None."""
        return None

    def configure(self, t0: float, states: Mapping[str, float], previous: Solution | None,
                  *, first: bool = False) -> dict[str, tuple[float, float]]:
        """Set bounds for a solve starting at ``t0`` from ``states``; return the phase times
        {phase: (t0, tf)} on which to shift ``previous``."""
        raise NotImplementedError

    def warm_guess(self, previous: Solution, times: Mapping[str, tuple[float, float]]) -> Guess:
        """The warm start of a re-solve on ``times``: ``previous`` shifted (primal and dual). An adapter whose
        phase structure changes in flight (burn → coast → insertion) overrides it."""
        return shifted_guess(previous, self.solver.transcribed.mesh, times)

    def bind_commands(self, command_at: Callable) -> None:
        """Receive the engine's ``command_at`` (e.g. to start a new plan from the attitude being commanded)."""

    def hold_reason(self, t_start: float, previous: Solution) -> str | None:
        """Why no re-solve should start at ``t_start`` (the plan ``previous`` is flown on), or None. E.g. the
        last seconds before a planned engine cut-off, or a coast between re-plans."""
        return None

    def refine_held_plan(self, state, plan, engine):
        """During a hold (``hold_reason``): the plan being flown refined from the measured ``state`` (an
        :class:`~.plan.ActivePlan`, e.g. ``plan.with_engine_off(...)``), or None to fly it as it is. ``engine``
        offers the guidance-model prediction (:meth:`~.engine.GuidanceEngine.first_crossing`)."""
        return None

    def relaxation(self, solution: Solution) -> float:
        """How much a path limit had to be relaxed in ``solution`` (0 when not at all), as a fraction of
        the limit."""
        return 0.0

    # -- commands -------------------------------------------------------------------------------------
    def node_commands(self, solution: Solution):
        """(times, thrust, quaternions (n, 4)) at the plan's nodes, time-ordered; knots may repeat."""
        raise NotImplementedError

    thrust_name: str = "T"

    def thrust_interpolant(self, solution: Solution) -> Callable:
        """Thrust between nodes from the plan's own interpolant (the LGL polynomial of each segment);
        accepts a time or an array of times."""
        from .plan import PiecewiseLglInterpolant
        return PiecewiseLglInterpolant(solution, self.thrust_name)

    def thrust_direction(self, quaternion: np.ndarray) -> np.ndarray:
        from ps_guidance.models.attitude import body_x_axis_components, normalize, rotate
        q = np.asarray(quaternion, dtype=float)
        if q.ndim == 1:
            # one quaternion (the predictions, ~10^4 a flight): R's first column in floats, the same numbers as
            # rotate() at a tenth of its cost
            return np.array(body_x_axis_components(*normalize(q).tolist()))
        return rotate(q, (1.0, 0.0, 0.0))

    def final_time(self, solution: Solution) -> float:
        return float(solution.phases[-1].tf)

    # -- prediction and cutoff -------------------------------------------------------------------------
    def derivative(self, t: float, x: np.ndarray, thrust: float, quaternion: np.ndarray) -> np.ndarray:
        """Guidance-model state rate (numpy) for delay compensation and cutoff prediction."""
        raise NotImplementedError

    def thrust_acceleration(self, x: np.ndarray, thrust: float, quaternion: np.ndarray) -> np.ndarray:
        """The commanded (nominal) thrust's acceleration at state ``x`` [m/s²], for thrust estimation."""
        raise NotImplementedError

    def dynamic_pressure(self, t: float, x: np.ndarray, wind: bool = True) -> float:
        """The guidance model's dynamic pressure [Pa] (0 for problems without an atmosphere); ``wind=False``
        leaves out the wind's present effect from the air data, if the model carries one."""
        return 0.0

    def planned_air(self, state: MeasuredState) -> tuple[float, float] | None:
        """The planner's own air at ``state``, before any in-flight estimate: (density [kg/m³], wind-free
        airspeed [m/s]); None: the problem has no atmosphere, and air data are ignored."""
        return None

    def set_air(self, density_scale: float, q_factor: float = 1.0) -> None:
        """Fly the NLP and the predictions in air ``density_scale`` times the planned density, and the near-term
        q limit with q times ``q_factor`` (the wind's present effect); the engine's air-data estimates
        (:class:`~.estimation.AirDensityEstimator`)."""
        self.air_density_scale, self.air_q_factor = float(density_scale), float(q_factor)

    axial_correction: bool = False
    """True when the NLP and the predictions fly an in-flight axial-force correction (:meth:`set_axial_correction`,
    :meth:`axial_force_model`; the ascent adapters)."""

    def set_axial_correction(self, corrections) -> None:
        """Fly the NLP and predictions with the axial force coefficient corrected by these basis coefficients."""
        raise NotImplementedError

    def cutoff_function(self, t: float, x: np.ndarray) -> float:
        """Negative before the target condition, >= 0 once it is reached (terminal cutoff)."""
        raise NotImplementedError

    def fallback_thrust_scale(self, t0: float, x0: np.ndarray, command_at: Callable, horizon_s: float):
        """(scale, note) for a fallback plan flown from state ``x0`` at ``t0`` with commands ``command_at``:
        the thrust scale in [0, 1] that keeps the path limits over ``horizon_s``; None when the problem has
        no such limit (the plan is flown as it is)."""
        return None


__all__ = ["GuidanceProblem", "shifted_guess"]
