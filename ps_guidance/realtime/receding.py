"""Receding fixed-horizon re-planning for regulation problems (Yan 2006, Sec. 2.3.1 and 2.3.4).

The launch engine (:mod:`.engine`) flies a *shrinking* horizon to insertion. Regulation problems (the
inverted pendulum, attitude stabilisation) need the other mode: every re-plan solves the same NLP on the
window [t_s, t_s + H] of fixed length H, from the state at t_s, with the window's end condition (e.g.
X(t_s + H) = 0). This module is that mode, as a separate engine with the same calling pattern
(``initialize``/``replan``/``command_at``), leaving the launch engine untouched.

* **Window**: the adapter's NLP has one phase with fixed times; each re-plan fixes the first node to the
  state (bounds) and moves both times with ``Solver.set_time`` (t0 = t_s, tf = t_s + H). Nothing is rebuilt.
* **Warm start**: the last good solution shifted onto the new window, primal and dual
  (:func:`.horizon.shifted_guess`); the part of the new window past the old one reads the old end value,
  which for a regulation window is the equilibrium the plan ends at.
* **Delay** (Eq. 2.104): a plan computed from a measurement at t_m becomes available at t_m + δ.
  ``compensate=True`` (Yan Fig. 2.2): predict the state to t_s = t_m + δ with the model and the commands
  being flown, solve from the prediction on [t_s, t_s + H]. ``compensate=False``: solve from the stale
  measurement on [t_m, t_m + H] and fly it late, U(t) = U_plan(t − δ) (the uncompensated delay of Eq. 2.104).
  Until a plan is available the previous one is flown (zero before the first: U(τ ≤ δτ) = 0).
* **Fallback**: a failed or timed-out re-solve keeps the previous plan (FALLBACK_PREVIOUS_PLAN; SOLVER_FAILED
  once the previous plan has run out), as the launch engine does.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from ps_guidance.solve import Solution, Solver

from .horizon import shifted_guess
from .types import IDENTITY_QUATERNION, Command, CommandStatus, MeasuredState, PlanSnapshot


class RegulationProblem:
    """Adapter base: one single-phase NLP with a fixed-length window. Subclasses set the attributes and
    implement :meth:`derivative`; :meth:`configure` usually needs no override."""

    name: str
    solver: Solver
    phase: str
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    control_names: tuple[str, ...]
    control_units: tuple[str, ...]
    control_lower: np.ndarray
    control_upper: np.ndarray
    horizon_s: float

    def derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Guidance-model state rate (numpy), for delay compensation."""
        raise NotImplementedError

    def initial_guess(self):
        return None

    def configure(self, t0: float, x: np.ndarray) -> dict[str, tuple[float, float]]:
        """Window [t0, t0 + H] from state ``x``; returns the phase times the warm start is shifted onto."""
        self.solver.fix_initial_state(self.phase, dict(zip(self.state_names, map(float, x))))
        self.solver.set_time(self.phase, t0=float(t0), tf=float(t0 + self.horizon_s))
        return {self.phase: (float(t0), float(t0 + self.horizon_s))}

    # -- message mapping (named states/controls with units, as MeasuredState.extra / Command.controls) --
    def keyed_state_names(self) -> tuple[str, ...]:
        return tuple(f"{n}[{u}]" for n, u in zip(self.state_names, self.state_units))

    def keyed_control_names(self) -> tuple[str, ...]:
        return tuple(f"{n}[{u}]" for n, u in zip(self.control_names, self.control_units))

    def vector_from_measurement(self, state: MeasuredState) -> np.ndarray:
        """The NLP state from ``state.extra`` (keys ``name[unit]`` or bare ``name``)."""
        values = []
        for name, keyed in zip(self.state_names, self.keyed_state_names()):
            if keyed in state.extra:
                values.append(state.extra[keyed])
            elif name in state.extra:
                values.append(state.extra[name])
            else:
                raise KeyError(f"measured state has no {keyed!r} in extra (has {sorted(state.extra)})")
        return np.array(values, dtype=float)

    def measurement(self, t: float, x: np.ndarray, sequence: int = 0) -> MeasuredState:
        """A MeasuredState carrying ``x`` as named extra states (position/velocity unused: zeros)."""
        return MeasuredState(time=float(t), position=np.zeros(3), velocity=np.zeros(3), mass=1.0,
                             sequence=sequence, frame_id="none",
                             extra={k: float(v) for k, v in zip(self.keyed_state_names(), x)})


@dataclass(frozen=True)
class RecedingConfig:
    """delay_s : δ of Eq. 2.104 (plan available δ after its measurement); compensate : predict the state
    across δ (Yan Fig. 2.2) instead of flying the stale plan late; prediction_step_s : RK4 step of the
    prediction; cold_max_iter / max_iter : IPOPT iteration caps (None = converge); preflight_first_plan : the
    first (cold) plan is computed before the start and is available at once (a real system plans before it
    engages); False applies the delay to it as well (Eq. 2.104 literally: zero command for the first δ)."""

    delay_s: float = 0.0
    preflight_first_plan: bool = True
    compensate: bool = True
    prediction_step_s: float = 0.01
    cold_max_iter: int = 3000
    max_iter: int | None = None


@dataclass(frozen=True)
class RecedingPlan:
    """An immutable flown plan: the solution, when it becomes available, and its time offset (δ when the
    delay is not compensated: the plan made for t is flown at t + δ)."""

    plan_id: int
    solution: Solution
    available_from: float
    time_offset: float
    status: CommandStatus
    reason: str
    snapshot: PlanSnapshot
    _node_times: np.ndarray = field(repr=False)
    _node_controls: np.ndarray = field(repr=False)

    @property
    def t_end(self) -> float:
        return float(self.solution.phases[0].tf) + self.time_offset

    def controls(self, t: float, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Plan controls at flown time ``t`` (LGL interpolant of the window, clipped to the bounds)."""
        values = self.solution.phases[0].interpolate(float(t) - self.time_offset)
        return np.clip(np.array([np.asarray(values[n]).reshape(-1)[0] for n in self.snapshot.control_names]), lower, upper)


@dataclass(frozen=True)
class RecedingRecord:
    time: float
    status: CommandStatus
    solver_status: str
    iterations: int
    solve_time_s: float
    wall_time_s: float
    warm: bool


class RecedingHorizonEngine:
    """See the module docstring. ``replan_vector(t, x)``/``controls_at(t)`` are the numpy fast paths used
    by offline loops; ``replan(MeasuredState)``/``command_at(t)`` the message-level ones."""

    def __init__(self, problem: RegulationProblem, config: RecedingConfig = RecedingConfig()):
        self.problem = problem
        self.config = config
        self._active: tuple[RecedingPlan, RecedingPlan | None] | None = None
        self._good: Solution | None = None
        self._lock = threading.Lock()
        self._next_id = 1
        self.records: list[RecedingRecord] = []

    @property
    def current_plan(self) -> RecedingPlan | None:
        return None if self._active is None else self._active[0]

    # ---- planning ----------------------------------------------------------------------------------
    def initialize(self, state: MeasuredState) -> PlanSnapshot:
        return self.initialize_vector(state.time, self.problem.vector_from_measurement(state), state.sequence)

    def replan(self, state: MeasuredState, wall_budget_s: float | None = None) -> PlanSnapshot:
        return self.replan_vector(state.time, self.problem.vector_from_measurement(state), wall_budget_s,
                                  sequence=state.sequence)

    def initialize_vector(self, t: float, x: np.ndarray, sequence: int = 0) -> PlanSnapshot:
        """Cold solve from the state ``x`` measured at ``t`` (nothing flown yet: no prediction)."""
        with self._lock:
            started = time.perf_counter()
            adapter = self.problem
            delay = 0.0 if self.config.preflight_first_plan else self.config.delay_s
            t_start = t + delay if self.config.compensate else t
            x_start = self._predict(t, np.asarray(x, float), t_start)    # zero command flown before the plan
            adapter.configure(t_start, x_start)
            solution = adapter.solver.solve(adapter.initial_guess(), warm=False, max_iter=self.config.cold_max_iter,
                                            costates=False)
            if not solution.success:
                raise RuntimeError(f"first receding-horizon solve failed: {solution.summary()}")
            self._good = solution
            plan = self._make_plan(solution, t, CommandStatus.OK, "", sequence, delay=delay)
            self._active = (plan, None)
            self._record(t, plan.status, solution, started)
            return plan.snapshot

    def replan_vector(self, t: float, x: np.ndarray, wall_budget_s: float | None = None, *,
                      sequence: int = 0) -> PlanSnapshot:
        """Warm re-solve from the state ``x`` measured at ``t``."""
        if self._active is None:
            return self.initialize_vector(t, x, sequence)
        with self._lock:
            started = time.perf_counter()
            adapter = self.problem
            plan = self._active[0]
            x = np.asarray(x, float)
            if not np.all(np.isfinite(x)):
                return self._fallback(t, "state contains NaN or Inf", started, None)
            t_start = t + self.config.delay_s if self.config.compensate else t
            x_start = self._predict(t, x, t_start)
            times = adapter.configure(t_start, x_start)
            guess = shifted_guess(self._good, adapter.solver.transcribed.mesh, times)
            remaining = None if wall_budget_s is None else max(wall_budget_s - (time.perf_counter() - started), 1e-3)
            solution = adapter.solver.solve(guess, max_wall_time=remaining, max_iter=self.config.max_iter,
                                            costates=False)
            if not solution.success:
                return self._fallback(t, f"re-solve {solution.status.value} ({solution.return_status})",
                                      started, solution)
            self._good = solution
            new_plan = self._make_plan(solution, t, CommandStatus.OK, "", sequence)
            self._active = (new_plan, plan)
            self._record(t, new_plan.status, solution, started)
            return new_plan.snapshot

    # ---- commands ------------------------------------------------------------------------------------
    def flown_plan(self, t: float) -> RecedingPlan | None:
        """The plan flown at ``t``: the newest once available, else the one before it."""
        active = self._active
        if active is None:
            return None
        plan, previous = active
        if t < plan.available_from:
            return previous
        return plan

    def controls_at(self, t: float) -> np.ndarray:
        """Control vector flown at ``t`` (zero before the first plan is available, Eq. 2.104)."""
        adapter = self.problem
        plan = self.flown_plan(t)
        if plan is None:
            return np.clip(np.zeros(len(adapter.control_names)), adapter.control_lower, adapter.control_upper)
        return plan.controls(t, adapter.control_lower, adapter.control_upper)

    def command_at(self, t: float) -> Command:
        adapter = self.problem
        plan = self.flown_plan(t)
        if plan is None:
            return Command(time=float(t), status=CommandStatus.WAITING, thrust=0.0,
                           thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=IDENTITY_QUATERNION,
                           reason="no plan available yet",
                           controls={k: 0.0 for k in adapter.keyed_control_names()})
        values = plan.controls(t, adapter.control_lower, adapter.control_upper)
        status, reason = plan.status, plan.reason
        if t > plan.t_end:
            status, reason = CommandStatus.SOLVER_FAILED, f"plan {plan.plan_id} ran out at {plan.t_end:.3f} s"
        return Command(time=float(t), status=status, thrust=0.0, thrust_direction=np.array([1.0, 0.0, 0.0]),
                       attitude=IDENTITY_QUATERNION, reason=reason, plan_id=plan.plan_id,
                       plan_age=float(t - plan.available_from), state_sequence=plan.snapshot.state_sequence,
                       controls={k: float(v) for k, v in zip(adapter.keyed_control_names(), values)})

    # ---- internals -----------------------------------------------------------------------------------
    def _predict(self, t: float, x: np.ndarray, t_target: float) -> np.ndarray:
        span = t_target - t
        if span <= 0.0:
            return x
        steps = max(1, int(math.ceil(span / self.config.prediction_step_s)))
        h = span / steps
        f = self.problem.derivative
        for _ in range(steps):
            u1 = self.controls_at(t)
            um = self.controls_at(t + 0.5 * h)
            u2 = self.controls_at(t + h)
            k1 = f(t, x, u1)
            k2 = f(t + 0.5 * h, x + 0.5 * h * k1, um)
            k3 = f(t + 0.5 * h, x + 0.5 * h * k2, um)
            k4 = f(t + h, x + h * k3, u2)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        return x

    def _make_plan(self, solution: Solution, t_measured: float, status, reason, sequence,
                   delay: float | None = None) -> RecedingPlan:
        adapter = self.problem
        phase = solution.phases[0]
        delay = self.config.delay_s if delay is None else delay
        offset = 0.0 if self.config.compensate else delay
        snapshot = PlanSnapshot(
            plan_id=self._next_id, status=status, problem=adapter.name, solver_status=solution.status.value,
            iterations=solution.iterations, solve_time=solution.solve_time_s, objective=solution.objective,
            max_defect=solution.max_defect, state_names=tuple(adapter.state_names),
            control_names=tuple(adapter.control_names), times=phase.time + offset,
            states=np.column_stack([phase.states[n] for n in adapter.state_names]),
            controls=np.column_stack([phase.controls[n] for n in adapter.control_names]),
            state_sequence=sequence)
        plan = RecedingPlan(self._next_id, solution, float(t_measured + delay), offset, status,
                            reason, snapshot, snapshot.times, snapshot.controls)
        self._next_id += 1
        return plan

    def _fallback(self, t, why, started, solution) -> PlanSnapshot:
        plan, previous = self._active
        covers = plan.t_end >= t + self.config.delay_s
        status = CommandStatus.FALLBACK_PREVIOUS_PLAN if covers else CommandStatus.SOLVER_FAILED
        flown = RecedingPlan(plan.plan_id, plan.solution, plan.available_from, plan.time_offset, status,
                             f"{why}: flying plan {plan.plan_id}", plan.snapshot, plan._node_times,
                             plan._node_controls)
        self._active = (flown, previous)
        self._record(t, status, solution, started)
        return PlanSnapshot(**{**plan.snapshot.__dict__, "status": status})

    def _record(self, t, status, solution, started) -> None:
        self.records.append(RecedingRecord(
            time=float(t), status=CommandStatus(status),
            solver_status=solution.status.value if solution is not None else "NOT_SOLVED",
            iterations=solution.iterations if solution is not None else 0,
            solve_time_s=solution.solve_time_s if solution is not None else 0.0,
            wall_time_s=time.perf_counter() - started,
            warm=bool(solution is not None and solution.warm_started)))


__all__ = ["RegulationProblem", "RecedingConfig", "RecedingPlan", "RecedingRecord", "RecedingHorizonEngine"]
