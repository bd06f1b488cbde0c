"""The real-time pseudospectral guidance engine (no ROS): measured state in, plan and commands out.

Interface the ROS guidance node wraps::

    engine = GuidanceEngine(problem_adapter, EngineConfig(latency_s=0.2))
    snapshot = engine.initialize(state)             # cold (pre-flight) solve
    snapshot = engine.replan(state, wall_budget_s)  # worker thread, every guidance period
    command = engine.command_at(t)                  # any thread, any rate: cheap interpolation
    engine.current_plan                             # the ActivePlan being flown

Each ``replan``:

1. **Delay compensation** (Yan §2.3.4): the plan it produces starts at t_s = state.time + latency, the time
   at which it will be available. The measured state is propagated to t_s with the guidance model and the
   commands of the plan being flown, and the NLP is solved from that predicted state.
2. **Horizon**: the adapter fixes the first node to the predicted state and moves the phase times
   (shrinking to insertion, or receding with a fixed length). Nothing is rebuilt.
3. **Warm start**: the last *good* solution shifted onto the new horizon, primal and dual
   (:func:`~.horizon.shifted_guess`), into the warm IPOPT instance (the adapter's settings; the burn–coast–
   burn ascent: mu_init 1e-8, pushes 1e-9, early exit, since a higher barrier is left holding the controls off
   their bounds when the early exit stops the solve; the single-phase ascent: 1e-5 / 1e-6).
4. **Deadline**: IPOPT gets the wall budget left after steps 1–3 (checked every iteration). On timeout,
   failure, or an unusable state the engine keeps flying the previous plan and says so
   (FALLBACK_PREVIOUS_PLAN; SOLVER_FAILED once that plan has run out); it never returns nothing. Before it
   falls back, a timed-out re-solve whose least-violating iterate is within ``deadline_feasibility_tol`` is
   flown instead (NEAR_FEASIBLE: a fresh, nearly consistent plan instead of a stale one). With a
   valid state the fallback is made safe for the path limit: the adapter returns a thrust scale that keeps
   q within the limit over ``fallback_horizon_s`` from the predicted state, and the previous plan is flown
   with it (the reason says so).
5. **Relaxation**: a solve that needed the q slack (the state already violates q) is flown and reported
   INFEASIBLE_RELAXED.
6. **Swap**: the new :class:`~.plan.ActivePlan` is published by a single reference assignment of an
   immutable (plan, previous plan) pair; ``command_at`` reads that pair once, so it never sees half a
   plan, and until t_s it keeps using the previous plan (the vehicle flies it while the solve runs).
7. **Holds**: the adapter may say that no re-solve should start now (``hold_reason``: the last seconds
   before a planned cut-off, a coast between re-plans); the plan is flown on and the call is recorded as
   not solved. During a hold the adapter may refine the plan being flown from the measured state
   (``refine_held_plan``, e.g. move its engine cut-off to a measured condition with
   :meth:`GuidanceEngine.first_crossing`).
8. **Terminal phase**: once the time-to-go is below ``terminal_time_s`` the engine stops re-solving, and
   each call refines the cutoff time by integrating the guidance model from the measured state with the
   plan's commands to the target condition; ``command_at`` then says CUTOFF from that time on.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

import numpy as np

from ps_guidance.models.airdata import AIR_DATA_READINGS
from ps_guidance.solve import SolveStatus

from .estimation import AirDensityEstimator, AxialForceEstimator, ThrustScaleEstimator
from .horizon import GuidanceProblem
from .plan import ActivePlan
from .types import IDENTITY_QUATERNION, Command, CommandStatus, MeasuredState, PlanSnapshot


LEFT_LIMIT_S = 1e-9   # s: RK4 end stages are evaluated this much inside the step (command jumps on edges)


@dataclass(frozen=True)
class EngineConfig:
    """Engine settings.

    latency_s : expected compute latency; plans start at state.time + latency_s (0: Rea's instantaneous
        optimizer).
    max_iter : IPOPT iteration cap per re-solve (Rea Cases III/IV: 10); None = converge (budget permitting).
    accept_capped_iterate : fly the iterate a capped solve stops at (Rea's scheme) instead of falling back.
    terminal_time_s : stop re-solving when the time-to-go is below this.
    early_crossing_s : a predicted target crossing more than this before the plan's own final time is taken
        for a pass-through, not the target, and the cutoff is the plan's final time instead (None: always the
        first crossing). Seen on dispersed coast flights: descending into the insertion, the last plan turns
        the velocity at nearly constant speed, |V| = V_f is first met 2.9 s before the plan's end, and the
        cutoff there left vr = -13.9 m/s (e 1.8e-3) from a plan that ends on target.
    cutoff_on_target : in the terminal phase cut off on the adapter's target condition; False = at the
        plan's final time (Rea: "fly the rest open-loop").
    thrust_mode, attitude_mode : command interpolation between nodes ("lgl"/"spline", "quaternion"/"euler").
    coast_threshold : thrust below this fraction of T_max is a coast (COAST, zero thrust, smooth slew).
    relaxation_tolerance : slack (fraction of the limit) above which a plan counts as relaxed.
    shift_warm_start : shift the previous solution onto the new horizon (else reuse its raw vectors).
    prediction_step_s : RK4 step of the delay and cutoff predictions.
    cold_max_iter : iteration cap of the pre-flight solve.
    fallback_throttle : when a re-solve misses its deadline (or fails) and the previous plan is flown,
        ask the adapter for a thrust scale that keeps the path limit (q) over the next
        ``fallback_horizon_s`` from the current state (``GuidanceProblem.fallback_thrust_scale``): a stale
        plan inside the q bucket otherwise overshoots q by the model mismatch it could not correct. The
        status stays FALLBACK_PREVIOUS_PLAN and the reason says which scale was applied.
    soft_deadline_fraction : with a wall budget, after this fraction of it IPOPT stops at the first iterate
        that meets the constraints within ``feasibility_tol`` (scaled NLP; ``Solver.solve(feasible_after=)``)
        and that feasible, not yet optimal, plan is flown (status OK/INFEASIBLE_RELAXED, the reason says so)
        and warm-starts the next cycle. Why: the misses were single 20–40-iteration re-solves whose iterates
        were feasible long before the dual tolerance was met; flying a feasible plan now beats flying the
        stale one. None: only the hard limit (TIME_LIMIT → fallback).
    post_solve_reserve_fraction : IPOPT's hard limit is the budget minus this fraction of it, kept for
        building the plan (coast search, attitude spline) after the solve, so the whole re-plan meets the
        budget and not only the IPOPT call.
    estimate_thrust_scale : estimate delivered/model thrust acceleration online from the measured states
        and use it in the delay, cutoff and fallback predictions, and in the NLPs that carry a thrust-scale
        parameter (the burn–coast–burn guidance). The estimate is the joint fit of the axial estimator when
        that runs (``estimate_axial_force``), else :class:`ThrustScaleEstimator` (exo-atmospheric samples only).
    estimate_air_density : estimate the air's density against the planned one, and the wind's present effect
        on q, from the measured states' air-data readings (:class:`AirDensityEstimator`; states without
        readings keep the density estimate and reset the wind factor) and fly them in the NLP (runtime
        parameters) and the predictions.
    wind_factor_forgetting : the wind factor's averaging (``AirDensityEstimator.wind_forgetting``: the weight
        the past keeps per reading; 0.5 = the last 2-3 readings). Why it matters: the NLP plans the near phase at
        the limit with the factor it is given, so a rise of the factor between cycles puts the pinned first
        node above the limit and makes the re-solve hard (session 19: 12 against 24 iterations on average for a
        fall against a rise). At 0.5 the factor jumps by ±0.5 % per reading from the airspeed noise alone.
    wind_factor_trend : the wind factor is a line fitted over the readings (``AirDensityEstimator.wind_trend``):
        no lag while the factor ramps (climbing into a jet), where a slower mean lets the truth's q over the
        limit (session 19: forgetting 0.8 as a mean put one of 20 timed seeds at 15.17 kPa).
    estimate_axial_force : estimate the guidance model's axial force coefficient error δC_A(M), jointly with
        the thrust scale, from pairs of measured states in the air (:class:`AxialForceEstimator`), and fly it in
        the NLP (runtime parameters) and the predictions; only for adapters whose NLP carries the correction
        (``problem.axial_correction``).
    axial_prior : the estimate's prior mean (one coefficient per knot of the adapter's Mach basis; e.g. the
        previous flight's estimate, ``fly --axial-prior``), also flown from lift-off; None: the guidance's own
        model (0).
    deadline_clock : what the budget is measured in: ``"wall"`` (flight: the guidance computer's own
        core) or ``"thread_cpu"`` (the re-plan thread's CPU time: emulates that dedicated core on a shared
        bench machine, where other jobs make wall time 2–4× the CPU time; benches say which they used).
    recover_after_failure : the re-solve after a failed one (deadline, solver failure) runs on the adapter's
        recovery instance (``Solver(recovery_options=)``, e.g. a higher initial barrier), when it has one.
    recovery_switch_fraction : with a wall budget and a recovery instance, a re-solve with no flyable iterate
        by this fraction of the budget is stopped, and the rest of the budget goes to the same warm start on
        the recovery instance (its first feasible iterate is flown). None: no switch within a cycle.
    deadline_feasibility_tol : with a wall budget, a re-solve that reaches its hard limit with no iterate
        feasible to ``feasibility_tol`` flies its least-violating iterate (``Solver.solve(
        least_violating_at_limit=True)``; with the recovery switch, the better of the two instances') instead
        of the previous plan, when that iterate's scaled violation is within this looser tolerance (solver
        status NEAR_FEASIBLE). Why: a miss flies a plan one or two cycles old. In timed Case IV/III flights (docs/realtime.md, session 12) 1e-3 turned 14-18 misses into 1-7
        at the same final mass within the run-to-run scatter. Probes of capped iterates found those at 1e-3
        within 0.05 deg of the converged attitude in easy cycles (the stale plan 0.03-0.26 deg off); in a
        hard q-bucket cycle even iterates feasible to 5e-6 were 0.5 deg off (the stale plan 0.19 deg), so
        feasibility at either tolerance does not make a plan near-optimal. None: only ``feasibility_tol``
        makes a plan flyable.
    stop_before_overrun : with a wall budget, IPOPT's hard limit also stops a re-solve whose next iteration,
        if as long as its last, would end past the limit (``Solver.solve(stop_before_overrun=True)``). Why:
        the limit is checked between iterations, and plans delivered one iteration late are misses.
    continuation_violation_tol : after a re-solve that timed out with no flyable iterate (the previous plan is
        flown), the next re-solve warm-starts from the iterate it stopped on (the least-violating one with
        ``deadline_feasibility_tol``), shifted onto the new horizon, when that iterate is finite, of the same
        NLP, and its scaled violation is within this tolerance. It is never flown. Why: after a miss the next
        cycle otherwise restarts from the same stale plan and may need the same too-long step again (session
        17: 16 cycles in a row missed); continuing the iterate spreads one long solve over cycles, as
        real-time iteration schemes do. None: restart from the last good plan.
    axial_estimate_after_publish : the axial estimator's sample from (previous, current) measured state runs
        after the re-plan has published its plan (or fallen back), not before the solve: its RK4 flight of the
        interval (~9 ms of thread CPU a cycle, session 20) leaves the path from measurement to plan, and the
        re-solve flies the correction learned up to the previous measurement (one cycle, 1 s, older; the
        estimate moves by a forgetting fit over tens of samples). The record's ``after_publish_cpu_s`` says what
        the sample cost. False: sampled before the solve, as until session 20.
    """

    latency_s: float = 0.0
    max_iter: int | None = None
    accept_capped_iterate: bool = False
    terminal_time_s: float = 3.0
    cutoff_on_target: bool = True
    early_crossing_s: float | None = 0.5
    thrust_mode: str = "lgl"
    attitude_mode: str = "quaternion"
    coast_threshold: float = 1e-3
    relaxation_tolerance: float = 1e-3
    shift_warm_start: bool = True
    prediction_step_s: float = 0.05
    cold_max_iter: int = 3000
    fallback_throttle: bool = True
    fallback_horizon_s: float = 2.0
    soft_deadline_fraction: float | None = None
    feasibility_tol: float = 1e-6
    post_solve_reserve_fraction: float = 0.0
    estimate_thrust_scale: bool = False
    estimate_air_density: bool = False
    wind_factor_forgetting: float = 0.5
    wind_factor_trend: bool = False
    estimate_axial_force: bool = False
    axial_prior: tuple | None = None
    deadline_clock: str = "wall"
    recover_after_failure: bool = True
    recovery_switch_fraction: float | None = None
    deadline_feasibility_tol: float | None = None
    stop_before_overrun: bool = False
    continuation_violation_tol: float | None = None
    axial_estimate_after_publish: bool = False


@dataclass(frozen=True)
class ReplanRecord:
    """Book-keeping of one engine call (for reports and benches)."""

    time: float
    status: CommandStatus
    solver_status: str
    iterations: int
    solve_time_s: float        # IPOPT call, wall
    cpu_time_s: float          # whole replan call, process CPU (the machine may be shared: wall > CPU)
    wall_time_s: float         # whole replan call, wall
    budget_s: float | None
    deadline_missed: bool
    relaxation: float
    solved: bool               # False in the terminal phase (no NLP solved)
    after_publish_cpu_s: float = 0.0   # thread CPU of the work after the plan was published (deferred estimates)


class GuidanceEngine:
    """See the module docstring."""

    def __init__(self, problem: GuidanceProblem, config: EngineConfig = EngineConfig()):
        if getattr(problem, "horizon", "shrinking") != "shrinking":
            raise ValueError(f"GuidanceEngine flies a shrinking horizon; {type(problem).__name__} asks for a "
                             f"{problem.horizon!r} one: regulation problems (receding fixed horizon) run on "
                             "ps_guidance.realtime.receding.RecedingHorizonEngine")
        self.problem = problem
        self.config = config
        self._active: tuple[ActivePlan, ActivePlan | None] | None = None
        self._good = None                 # last successful core Solution (warm-start source)
        self._continuation = None         # a timed-out iterate the next re-solve starts from (never flown)
        self._solve_lock = threading.Lock()
        self._deferred = None             # (last, state, flown pair) of an axial sample run after publishing
        self._next_plan_id = 1
        self.records: list[ReplanRecord] = []
        self.terminal = False
        self._cpu_started = time.process_time()
        self.thrust_estimator = ThrustScaleEstimator()
        self.air_estimator = AirDensityEstimator(wind_forgetting=config.wind_factor_forgetting,
                                                 wind_trend=config.wind_factor_trend)
        basis = getattr(problem, "axial_basis", None)
        self.axial_estimator = None
        if config.estimate_axial_force and problem.axial_correction and basis is not None:
            self.axial_estimator = AxialForceEstimator(basis, prior_corrections=config.axial_prior)
            if config.axial_prior is not None:
                problem.set_axial_correction(self.axial_estimator.planning_corrections)
        self._last_measured: MeasuredState | None = None
        self._recovering = False          # the last re-solve failed: the next one runs on the recovery instance
        if config.deadline_clock not in ("wall", "thread_cpu"):
            raise ValueError(f"deadline_clock must be 'wall' or 'thread_cpu', not {config.deadline_clock!r}")
        self._clock = time.thread_time if config.deadline_clock == "thread_cpu" else time.perf_counter
        self._clock_started = 0.0
        problem.bind_commands(self.command_at)

    # ---- public interface -------------------------------------------------------------------------
    @property
    def current_plan(self) -> ActivePlan | None:
        active = self._active
        return None if active is None else active[0]

    def initialize(self, state: MeasuredState) -> PlanSnapshot:
        """Cold (pre-flight) solve from ``state``; raises if no plan can be found (nothing to fly)."""
        with self._solve_lock:
            started = time.perf_counter()
            self._cpu_started = time.process_time()
            self._clock_started = self._clock()
            reason = state.invalid_reason()
            if reason is not None:
                raise ValueError(f"cannot initialise guidance from an invalid state: {reason}")
            adapter = self.problem
            self._last_measured = state
            states = adapter.states_from_measurement(state)
            adapter.configure(state.time, states, None, first=True)
            solution = adapter.solver.solve(adapter.initial_guess(), warm=False, max_iter=self.config.cold_max_iter,
                                            costates=False)
            if not solution.success and np.isfinite(solution.objective):
                # a cold solve that stalls near the optimum (dispersed lift-off states: feasible to 1e-9 but
                # the dual infeasibility stuck above tol) is finished by the real-time instance from there
                retry = adapter.solver.solve(solution, warm=True, max_iter=self.config.cold_max_iter, costates=False)
                if retry.success:
                    solution = retry
            if not solution.success:
                raise RuntimeError(f"pre-flight solve failed: {solution.summary()}")
            self._good = solution
            plan = self._make_plan(solution, state, self._status_of(solution), "")
            self._active = (plan, None)
            self.terminal = False
            self._record(state.time, plan.status, solution, started, None, solved=True)
            return plan.snapshot

    def replan(self, state: MeasuredState, wall_budget_s: float | None = None) -> PlanSnapshot:
        """Warm re-solve from ``state`` within ``wall_budget_s`` (see the module docstring)."""
        with self._solve_lock:
            self._deferred = None
            snapshot = self._replan(state, wall_budget_s)
            if self._deferred is not None:
                self._run_deferred_axial_estimate(*self._deferred)
            return snapshot

    def _run_deferred_axial_estimate(self, last, state, flown_pair) -> None:
        """The axial sample of ``EngineConfig.axial_estimate_after_publish``, on the commands of ``flown_pair``
        (the (plan, previous) pair that flew up to ``state``), its cost added to the call's record."""
        self._deferred = None
        started = time.thread_time()
        self._update_axial_estimate(last, state, flown_pair)
        if self.records:
            self.records[-1] = replace(self.records[-1], after_publish_cpu_s=time.thread_time() - started)

    def _replan(self, state: MeasuredState, wall_budget_s: float | None) -> PlanSnapshot:
        started = time.perf_counter()
        self._cpu_started = time.process_time()
        self._clock_started = self._clock()
        if self._active is None:
            return self.initialize(state)
        plan = self._active[0]
        reason = state.invalid_reason()
        if reason is not None:
            return self._fallback(state, f"state rejected: {reason}", started, wall_budget_s, None, valid=False)
        last, self._last_measured = self._last_measured, state
        if self.config.estimate_thrust_scale and self.axial_estimator is None:
            self._update_thrust_estimate(last, state)      # else the axial estimator's joint fit owns it
        if self.config.estimate_air_density:
            self._update_air_estimate(state)
        if self.axial_estimator is not None:
            if self.config.axial_estimate_after_publish:
                self._deferred = (last, state, self._active)    # the commands flown up to ``state``
            else:
                self._update_axial_estimate(last, state)
        t_start = state.time + self.config.latency_s
        adapter = self.problem
        if self.terminal or adapter.final_time(plan.solution) - t_start < self.config.terminal_time_s:
            return self._terminal_update(state, started, wall_budget_s)
        hold = adapter.hold_reason(t_start, self._good)
        if hold is not None:
            refined = adapter.refine_held_plan(state, plan, self)
            if refined is not None:
                plan = refined
                self._active = (refined, self._active[1])
            self._record(state.time, self.command_at(t_start).status, None, started, wall_budget_s, solved=False)
            return plan.snapshot
        predicted = self._predict(state, t_start)
        states = adapter.states_from_measurement(predicted)
        times = adapter.configure(t_start, states, self._good)
        source, self._continuation = self._continuation, None
        if source is None or source.nlp.layout_key != adapter.solver.transcribed.layout_key:
            source = self._good
        guess = adapter.warm_guess(source, times) if self.config.shift_warm_start else source
        remaining = soft = None
        if wall_budget_s is not None:
            elapsed = self._clock() - self._clock_started
            reserve = self.config.post_solve_reserve_fraction * wall_budget_s
            remaining = max(wall_budget_s - reserve - elapsed, 1e-3)
            if self.config.soft_deadline_fraction is not None:
                soft = max(self.config.soft_deadline_fraction * wall_budget_s - elapsed, 0.0)
        has_recovery = getattr(adapter.solver, "recovery_options", None) is not None
        recovery = self._recovering and self.config.recover_after_failure and has_recovery
        switch = None
        if (remaining is not None and has_recovery and not recovery
                and self.config.recovery_switch_fraction is not None):
            switch = max(self.config.recovery_switch_fraction * wall_budget_s
                         - (self._clock() - self._clock_started), 1e-3)
        keep = self.config.deadline_feasibility_tol is not None    # a timed-out iterate may be flown
        solution = adapter.solver.solve(guess, max_wall_time=remaining if switch is None else min(remaining, switch),
                                        max_iter=self.config.max_iter, feasible_after=soft,
                                        feasibility_tol=self.config.feasibility_tol, clock=self._clock,
                                        costates=False, recovery=recovery, least_violating_at_limit=keep,
                                        stop_before_overrun=self.config.stop_before_overrun)
        stopped = [solution]
        if switch is not None and switch < remaining and solution.status == SolveStatus.TIME_LIMIT:
            # no flyable iterate by the switch: the rest of the budget goes to the recovery instance
            left = wall_budget_s - reserve - (self._clock() - self._clock_started)
            if left > 1e-3:
                recovery = True
                solution = adapter.solver.solve(guess, max_wall_time=left, max_iter=self.config.max_iter,
                                                feasible_after=0.0, feasibility_tol=self.config.feasibility_tol,
                                                clock=self._clock, costates=False, recovery=True,
                                                least_violating_at_limit=keep,
                                                stop_before_overrun=self.config.stop_before_overrun)
                stopped.append(solution)
        if solution.status == SolveStatus.TIME_LIMIT:
            near = self._near_feasible(stopped)
            if near is not None:
                recovery = recovery and near is solution
                solution = replace(near, status=SolveStatus.NEAR_FEASIBLE)
        capped_ok = (solution.status == SolveStatus.MAX_ITER and self.config.accept_capped_iterate
                     and np.isfinite(solution.objective))
        self._recovering = not (solution.usable or capped_ok)
        if not (solution.usable or capped_ok):
            why = f"re-solve {solution.status.value} ({solution.return_status}) after {solution.iterations} it"
            tol = self.config.continuation_violation_tol
            if (tol is not None and solution.status == SolveStatus.TIME_LIMIT and np.all(np.isfinite(solution.nlp.x))
                    and np.isfinite(solution.max_violation) and solution.max_violation <= tol):
                self._continuation = solution
                why += "; the next re-solve continues from its iterate"
            return self._fallback(state, why, started, wall_budget_s, solution)
        self._good = solution          # capped: Rea flew (and restarted from) the capped iterate
        status = self._status_of(solution)
        if solution.success:
            note = ""
        elif solution.status == SolveStatus.FEASIBLE:
            note = (f"feasible iterate at the soft deadline ({solution.iterations} it, "
                    f"{1e3 * solution.solve_time_s:.0f} ms; not yet optimal)")
        elif solution.status == SolveStatus.NEAR_FEASIBLE:
            note = (f"near-feasible iterate at the hard limit ({solution.iterations} it, violation "
                    f"{solution.max_violation:.1e} <= {self.config.deadline_feasibility_tol:.0e}; not yet "
                    f"feasible to {self.config.feasibility_tol:.0e})")
        else:
            note = f"capped iterate ({solution.iterations} it, not converged)"
        if recovery:
            note = (note + "; " if note else "") + "re-solved on the recovery instance after a failed re-solve"
        new_plan = self._make_plan(solution, predicted, status, note)
        self._active = (new_plan, plan)
        self._record(state.time, status, solution, started, wall_budget_s, solved=True)
        return new_plan.snapshot

    def step(self, state: MeasuredState, wall_budget_s: float | None = None) -> tuple[Command, PlanSnapshot]:
        """Re-plan from ``state`` and return the command for ``state.time`` with the resulting plan."""
        snapshot = self.replan(state, wall_budget_s)
        return self.command_at(state.time), snapshot

    def flown_switches(self, pair=None) -> tuple[float, ...]:
        """Sorted engine on/off times of the plans ``command_at`` reads (the active plan and, before its
        start, the previous one; or those of an earlier (plan, previous) ``pair``): integrations of the flown
        commands end their steps on them."""
        active = self._active if pair is None else pair
        if active is None:
            return ()
        return tuple(sorted(x for plan in active if plan is not None for x in engine_switches(plan)))

    def command_at(self, t: float) -> Command:
        """The command at mission time ``t`` from the plan being flown (cheap; safe from any thread)."""
        plan = self._plan_flown_at(t)
        if plan is None:
            return Command(time=float(t), status=CommandStatus.WAITING, thrust=0.0,
                           thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=IDENTITY_QUATERNION,
                           reason="guidance not initialised")
        return plan.command(t)

    def flown_controls(self, t: float, pair=None) -> tuple[float, np.ndarray]:
        """(thrust, attitude) of :meth:`command_at` at ``t``, without building the command (the predictions);
        with ``pair``, of an earlier (plan, previous) pair."""
        plan = self._plan_flown_at(t, pair)
        return (0.0, IDENTITY_QUATERNION) if plan is None else plan.thrust_and_attitude(t)

    def _plan_flown_at(self, t: float, pair=None) -> ActivePlan | None:
        """The plan whose commands fly at ``t``: the previous one before the active plan starts (unless the
        active plan's cut-off is already past), else the active one; None before the first plan. One read of
        the (plan, previous) pair, so a concurrent re-plan is seen whole or not at all."""
        active = self._active if pair is None else pair
        if active is None:
            return None
        plan, previous = active
        if previous is not None and t < plan.t_start and not (plan.cutoff_time is not None and t >= plan.cutoff_time):
            return previous
        return plan

    # ---- internals --------------------------------------------------------------------------------
    def _near_feasible(self, stopped):
        """The least-violating of the iterates a timed-out re-solve stopped on, if it is within
        ``deadline_feasibility_tol`` and finite; else None (the previous plan is flown)."""
        tol = self.config.deadline_feasibility_tol
        if tol is None:
            return None
        candidates = [s for s in stopped if s.status == SolveStatus.TIME_LIMIT and np.isfinite(s.objective)
                      and np.isfinite(s.max_violation) and np.all(np.isfinite(s.nlp.x))]
        if not candidates:
            return None
        best = min(candidates, key=lambda s: s.max_violation)
        return best if best.max_violation <= tol else None

    def _status_of(self, solution) -> CommandStatus:
        relaxation = self.problem.relaxation(solution)
        return CommandStatus.INFEASIBLE_RELAXED if relaxation > self.config.relaxation_tolerance else CommandStatus.OK

    def _make_plan(self, solution, state: MeasuredState, status: CommandStatus, reason: str) -> ActivePlan:
        adapter = self.problem
        times, thrust, quats = adapter.node_commands(solution)
        plan_id = self._next_plan_id
        self._next_plan_id += 1
        states = np.column_stack([np.concatenate([p.states[n] for p in solution.phases]) for n in adapter.state_names])
        controls = np.column_stack([np.concatenate([p.controls[n] for p in solution.phases])
                                    for n in adapter.control_names])
        starts, count = [], 0
        for p in solution.phases:
            starts.append(count)
            count += p.time.size
        snapshot = PlanSnapshot(
            plan_id=plan_id, status=status, problem=adapter.name, solver_status=solution.status.value,
            iterations=solution.iterations, solve_time=solution.solve_time_s, objective=solution.objective,
            max_defect=solution.max_defect, state_names=tuple(adapter.state_names),
            control_names=tuple(adapter.control_names), times=times, states=states, controls=controls,
            phase_start_index=tuple(starts), state_sequence=state.sequence)
        if status == CommandStatus.INFEASIBLE_RELAXED:
            reason = (reason + "; " if reason else "") + (
                f"path limit relaxed by {100 * adapter.relaxation(solution):.2f} % (state already violates it)")
        cutoff = None if self.config.cutoff_on_target else adapter.final_time(solution)
        return ActivePlan.build(snapshot, solution, times, thrust, quats, max_thrust=adapter.max_thrust,
                                direction=adapter.thrust_direction, thrust_mode=self.config.thrust_mode,
                                attitude_mode=self.config.attitude_mode,
                                thrust_interpolant=adapter.thrust_interpolant(solution),
                                coast_threshold=self.config.coast_threshold, status=status, reason=reason,
                                cutoff_time=cutoff)

    def _fallback(self, state, why: str, started: float, budget, solution, *, valid: bool = True) -> PlanSnapshot:
        plan, previous = self._active
        t_start = state.time + self.config.latency_s
        covers = plan.t_end >= t_start
        status = CommandStatus.FALLBACK_PREVIOUS_PLAN if covers else CommandStatus.SOLVER_FAILED
        reason = f"{why}: flying plan {plan.snapshot.plan_id}" + ("" if covers else " past its end")
        flown = plan.with_status(status, reason)
        if valid and self.config.fallback_throttle:
            predicted = self._predict(state, t_start)          # under the commands being flown
            base = plan.with_throttle(None)
            limit = self.problem.fallback_thrust_scale(t_start, self.problem.state_vector(predicted), base.command,
                                                       self.config.fallback_horizon_s)
            if limit is not None:
                scale, note = limit
                if scale < 1.0:
                    flown = flown.with_throttle(scale, t_start).with_status(status, f"{reason}; {note}")
                else:
                    flown = flown.with_throttle(None)
        self._active = (flown, previous)
        self._record(state.time, status, solution, started, budget, solved=solution is not None)
        snap = plan.snapshot
        return PlanSnapshot(**{**snap.__dict__, "status": status})

    def _terminal_update(self, state: MeasuredState, started: float, budget) -> PlanSnapshot:
        """No more re-solves: refine the cutoff time from the measured state (or, for Rea's open-loop end,
        keep the plan's final time)."""
        self.terminal = True
        if self.config.cutoff_on_target:
            self._set_cutoff_from(state)
        plan = self._active[0]
        self._record(state.time, plan.status, None, started, budget, solved=False)
        return plan.snapshot

    def _set_cutoff_from(self, state: MeasuredState) -> float:
        """The active plan's cutoff re-predicted from ``state`` (call with the solve lock held)."""
        plan, previous = self._active
        cutoff = self._predict_cutoff(state, plan)
        self._active = (plan.with_cutoff(cutoff), previous)
        return cutoff

    def refresh_cutoff(self, state: MeasuredState, wait_s: float = 0.05) -> float | None:
        """In the terminal phase, re-predict the cutoff from ``state`` without a re-plan record; the new
        cutoff time, or None (not terminal, no target cutoff, an invalid state, or the worker holds the
        lock longer than ``wait_s``).

        For callers that see states faster than the guidance period (guidance_node answers every 0.1 s state,
        re-plans every 1 s): the cutoff predicted at a re-plan is flown open loop for up to a period, and any
        thrust the truth flies differently from the plan's interpolant (sim_node holds each command over its
        cycle) accumulates into the cutoff speed. Measured over DDS on ours-IV: |dv| 0.32-0.34 m/s, e 9e-5
        from a 1-s-old prediction."""
        if not (self.terminal and self.config.cutoff_on_target) or state.invalid_reason() is not None:
            return None
        if not self._solve_lock.acquire(timeout=wait_s):
            return None
        try:
            cutoff = self._active[0].cutoff_time
            if cutoff is not None and state.time >= cutoff:
                return cutoff
            return self._set_cutoff_from(state)
        finally:
            self._solve_lock.release()

    def _rk4(self, x: np.ndarray, t: float, h: float, controls_at) -> np.ndarray:
        """One RK4 step of the guidance model under ``controls_at(t) -> (thrust, attitude)``."""
        adapter = self.problem

        def f(tt, xx):
            thrust, attitude = controls_at(tt)
            return adapter.derivative(tt, xx, thrust, attitude)

        k1 = f(t + LEFT_LIMIT_S, x)                    # one-sided end stages: a command jump may sit on an edge
        k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
        k4 = f(t + h - LEFT_LIMIT_S, x + h * k3)
        return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    def _update_thrust_estimate(self, last: MeasuredState | None, state: MeasuredState) -> None:
        """One sample of :class:`ThrustScaleEstimator` from the previous measured state to ``state``: the
        guidance model (at the current scale) is flown with the commands flown in between, and its thrust
        velocity increment is accumulated with the same RK4 weights; the new scale goes into the model
        (``problem.thrust_model_scale``) used by the delay, cutoff and fallback predictions."""
        estimator, adapter = self.thrust_estimator, self.problem
        if last is None or not 0.0 < state.time - last.time <= estimator.max_interval_s:
            return
        x, t = adapter.state_vector(last), last.time
        if adapter.dynamic_pressure(t, x) > estimator.q_gate_pa:
            return
        if self.command_at(t).thrust <= 0.0 and self.command_at(state.time).thrust <= 0.0:
            return                                   # coasting (or cut off) at both ends: nothing to learn
        # the thrust's share only, and only below the gate: past it the aerodynamic share is not negligible
        flown = self._fly_flown_commands(
            x, t, state.time, estimator.step_s,
            lambda ts, xs, thrust, attitude: (adapter.thrust_acceleration(xs, thrust, attitude),),
            stop=lambda ts, xs: adapter.dynamic_pressure(ts, xs) > estimator.q_gate_pa)
        if flown is None:
            return
        x, (thrust_dv,) = flown
        residual = np.asarray(state.velocity) - x[3:6]
        adapter.thrust_model_scale = estimator.update(residual, thrust_dv, adapter.thrust_model_scale)

    def _fly_flown_commands(self, x: np.ndarray, t0: float, t1: float, step_s: float, integrand, stop=None,
                            pair=None):
        """The guidance model flown by RK4 from ``x`` at ``t0`` to ``t1`` under the commands flown
        (:meth:`_interval_steps`), with the integrals ∫ integrand(t, x, thrust, attitude) dt (a tuple of arrays)
        accumulated with the same stage weights, so that they belong to the same predicted path. Returns
        (x(t1), integrals), or None as soon as ``stop(t, x)`` holds at the end of a step. The end stages are
        one-sided: a command jump sits on a step's edges. ``pair``: the commands of an earlier (plan, previous)
        pair (:meth:`flown_controls`)."""
        adapter, integrals = self.problem, None
        for t, h in self._interval_steps(t0, t1, step_s, pair):
            slopes = []
            for dt, weight in ((0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)):
                xs = x if not slopes else x + dt * h * slopes[-1]
                ts = t + dt * h + {0.0: LEFT_LIMIT_S, 1.0: -LEFT_LIMIT_S}.get(dt, 0.0)
                thrust, attitude = self.flown_controls(ts, pair)
                slopes.append(adapter.derivative(ts, xs, thrust, attitude))
                w = weight * h / 6.0
                values = integrand(ts, xs, thrust, attitude)
                integrals = ([w * v for v in values] if integrals is None
                             else [total + w * v for total, v in zip(integrals, values)])
            k1, k2, k3, k4 = slopes
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            if stop is not None and stop(t + h, x):
                return None
        return x, tuple(integrals)

    def _interval_steps(self, t0: float, t1: float, step_s: float, pair=None) -> list[tuple[float, float]]:
        """(start, length) of the RK4 steps of a prediction over [t0, t1] under the commands flown. Why steps end
        on the jumps: the commands jump where the plan computed from the previous state took over (its t_start)
        and at ignitions, cut-offs and throttle ends; a jump inside a step biases the prediction by ~1 % of a
        step's thrust increment."""
        plan = (self._active if pair is None else pair)[0]
        jumps = {plan.t_start} | ({plan.throttle[1]} if plan.throttle is not None else set())
        jumps |= set(self.flown_switches(pair))
        breaks = [t0] + sorted(j for j in jumps if t0 < j < t1) + [t1]
        edges = []
        for a, b in zip(breaks[:-1], breaks[1:]):
            n = max(1, int(math.ceil((b - a) / step_s)))
            edges += [(a + (b - a) * k / n, (b - a) / n) for k in range(n)]
        return edges

    def _update_axial_estimate(self, last: MeasuredState | None, state: MeasuredState, pair=None) -> None:
        """One sample of :class:`AxialForceEstimator` from the pair (``last``, ``state``): the guidance model
        flown between them with the commands issued, integrating the thrust's, each Mach basis function's and
        the model's own axial-force velocity increments (RK4 weights) beside the state; then the new correction
        into the adapter (NLP parameters at the next configure, and the predictions). ``pair``: the (plan,
        previous) pair that flew the interval, when a newer plan has been published since (deferred sample)."""
        estimator, adapter = self.axial_estimator, self.problem
        if last is None or not 0.0 < state.time - last.time <= estimator.max_interval_s:
            return
        x_start, x_end = adapter.state_vector(last), adapter.state_vector(state)
        flown = max(adapter.dynamic_pressure(last.time, x_start, wind=False),
                    adapter.dynamic_pressure(state.time, x_end, wind=False)) >= estimator.flown_min_q_pa
        if self.flown_controls(last.time, pair)[0] <= 0.0 or self.flown_controls(state.time, pair)[0] <= 0.0:
            return                       # the joint fit's thrust profile assumes the engine burns throughout
        basis = estimator.basis

        def regressors(ts, xs, thrust, attitude):
            body_x, qa_per_m, mach, c_a = adapter.axial_force_model(xs, attitude)
            return (adapter.thrust_acceleration(xs, thrust, attitude),
                    -qa_per_m * np.outer(body_x, basis.values(mach)), -qa_per_m * c_a * body_x)

        x, (thrust_dv, axial_dv, model_axial_dv) = self._fly_flown_commands(x_start, last.time, state.time,
                                                                            estimator.step_s, regressors, pair=pair)
        residual = np.asarray(state.velocity) - x[3:6]
        mach = max(adapter.axial_force_model(xe, self.flown_controls(te, pair)[1])[2]      # the interval's highest
                   for xe, te in ((x_start, last.time), (x_end, state.time)))
        before = adapter.axial_corrections
        corrections = estimator.update(residual, thrust_dv, axial_dv, model_axial_dv, adapter.air_q_factor,
                                       adapter.thrust_model_scale, before, mach, flown)
        if not np.array_equal(corrections, before):
            adapter.set_axial_correction(corrections)
        if self.config.estimate_thrust_scale:
            # the joint fit's thrust scale is the engine's thrust estimate (predictions, and the NLPs that carry
            # it): it samples the whole burn, in the air too, where the q < 5 Pa estimator takes none; session
            # 14 measured it within 0.036 % at the end of 20 dispersed flights (the q-gated one had not moved
            # from 1 by 60 s, against a truth of 0.987)
            adapter.thrust_model_scale = float(np.clip(estimator.thrust_scale, *self.thrust_estimator.bounds))

    def _update_air_estimate(self, state: MeasuredState) -> None:
        """The air-data reading of ``state`` (none: NaN) into :class:`AirDensityEstimator`, and its density
        scale and wind factor into the adapter (NLP parameters and predictions)."""
        planned = self.problem.planned_air(state)
        if planned is None:
            return
        q, airspeed = (state.extra.get(name, math.nan) for name in AIR_DATA_READINGS)
        estimator = self.air_estimator
        estimator.update(q, airspeed, *planned, time=state.time)
        if (estimator.scale, estimator.q_factor) != (self.problem.air_density_scale, self.problem.air_q_factor):
            self.problem.set_air(estimator.scale, estimator.q_factor)

    def _predict(self, state: MeasuredState, t_target: float) -> MeasuredState:
        """Delay compensation: the state at ``t_target`` under the commands currently flown."""
        span = t_target - state.time
        if span <= 0.0:
            return state
        x, t = self.problem.state_vector(state), state.time
        steps = max(1, int(math.ceil(span / self.config.prediction_step_s)))
        h = span / steps
        switches = self.flown_switches()
        while t < t_target - 1e-12:
            step = _step_to_switch(t, min(h, t_target - t), switches)
            x = self._rk4(x, t, step, self.flown_controls)
            t += step
        return self.problem.measurement_from_vector(state, t_target, x)

    def _predict_cutoff(self, state: MeasuredState, plan: ActivePlan) -> float:
        """First time the target condition holds, integrating from the measured state with the plan's
        commands (no cutoff applied while predicting); bisection on the last step."""
        adapter = self.problem
        final = adapter.final_time(plan.solution)
        horizon = final + max(2.0 * self.config.terminal_time_s, 5.0)
        crossing = self.first_crossing(state, plan.with_cutoff(None), adapter.cutoff_function, horizon,
                                       default=final, switches=engine_switches(plan))
        early = self.config.early_crossing_s
        if early is not None and crossing < final - early and final > state.time:
            return final         # met on the way (see EngineConfig.early_crossing_s): fly the plan to its end
        return crossing

    def first_crossing(self, state: MeasuredState, command_at, condition, horizon: float, *,
                       default: float, switches=()) -> float:
        """First time ``condition(t, x)`` is >= 0 along the guidance model flown from the measured ``state``
        with ``command_at`` (a callable t -> :class:`Command`, or an :class:`ActivePlan`, whose commands are
        then integrated without being built) (RK4 steps of ``prediction_step_s``, bisection on the step that crosses);
        ``state.time`` if it already holds; the time of its largest value up to ``horizon`` if it never
        does (``default`` if it never increases). Used by the terminal cutoff and by adapters' holds (the
        coast guidance's apogee cut-off). Steps end on ``switches`` (engine off/on times of ``command_at``:
        RK4 across a thrust jump mis-weights it)."""
        if hasattr(command_at, "thrust_and_attitude"):
            controls_at = command_at.thrust_and_attitude
        else:
            def controls_at(tt):
                command = command_at(tt)
                return command.thrust, command.attitude
        x, t = self.problem.state_vector(state), state.time
        if condition(t, x) >= 0.0:
            return t
        h = self.config.prediction_step_s
        switches = sorted(switches)
        best_t, best_value = default, -math.inf
        while t < horizon:
            step = _step_to_switch(t, min(h, horizon - t), switches)
            x_next = self._rk4(x, t, step, controls_at)
            value = condition(t + step, x_next)
            if value >= 0.0:
                lo, hi = 0.0, step
                for _ in range(30):
                    mid = 0.5 * (lo + hi)
                    if condition(t + mid, self._rk4(x, t, mid, controls_at)) >= 0.0:
                        hi = mid
                    else:
                        lo = mid
                return t + hi
            if value > best_value:
                best_t, best_value = t + step, value
            x, t = x_next, t + step
        return best_t             # never reached: where the condition came closest

    def _record(self, t, status, solution, started, budget, *, solved: bool) -> None:
        wall = time.perf_counter() - started
        on_clock = self._clock() - self._clock_started      # the budget's own clock (wall or thread CPU)
        solve_time = solution.solve_time_s if solution is not None else 0.0
        missed = bool(budget is not None and solved and (
            on_clock > budget or (solution is not None and solution.status == SolveStatus.TIME_LIMIT)))
        relaxation = self.problem.relaxation(solution) if solution is not None and solution.usable else 0.0
        self.records.append(ReplanRecord(
            time=float(t), status=CommandStatus(status),
            solver_status=solution.status.value if solution is not None else "NOT_SOLVED",
            iterations=solution.iterations if solution is not None else 0, solve_time_s=solve_time,
            cpu_time_s=time.process_time() - self._cpu_started,
            wall_time_s=wall, budget_s=budget, deadline_missed=missed, relaxation=relaxation, solved=solved))


__all__ = ["EngineConfig", "GuidanceEngine", "ReplanRecord"]


def engine_switches(plan) -> tuple[float, ...]:
    """The times ``plan`` switches the engine off or on: its coasts' starts and ends, a held burn's end."""
    times = [c.start for c in plan.coasts] + [c.end for c in plan.coasts]
    if getattr(plan, "burn_hold", None) is not None:
        times.append(plan.burn_hold[1])
    return tuple(times)


def _step_to_switch(t: float, step: float, switches) -> float:
    """``step`` shortened to end on the first switch inside (t, t + step)."""
    for switch in switches:
        if t + 1e-9 < switch < t + step:
            return switch - t
    return step
