"""Inverted pendulum on a cart flown closed loop (Yan 2006, Sec. 2.4.2–2.4.3, Figs. 2.5–2.12).

Truth: Eqs. 2.93–2.96 integrated with RK4 at ``step_s`` (2 ms: a multiple of every period and delay),
the control held over each step, process noise (Eq. 2.100) on the accelerations: a random acceleration of
variance Q_dyn (our reading of the printed (m/s)², (rad/s)² as (m/s²)², (rad/s²)²) drawn every inner period
(0.05 s) and held, i.e. white noise of density Q_dyn·0.05 s for the EKF. (Reading Q_dyn itself as the
density, 20× stronger, leaves the pendulum wandering by ±4° after 3 s: not Yan's "almost still".)
Measurements of all four states every inner period with the variances of Eq. 2.101
(printed in m², (m/s)², deg², (deg/s)²; converted to rad here).

Guidance, per Yan Fig. 2.1/2.2:

* **outer loop** every 0.5 s: :class:`~ps_guidance.realtime.receding.RecedingHorizonEngine` re-solves the
  nonlinear 10-s LGL window (X(t0 + 10) = 0) from the EKF estimate, warm;
* **inner loop** every 0.05 s: :class:`~ps_guidance.realtime.ltv_tracking.LtvTrackingQP` tracks the flown
  outer plan over the rest of its window with the total force within ±3 N (Eq. 2.85); if it fails the
  plant gets the outer-loop force alone ("the inner loop will track previous trajectories");
* **delays** (Eq. 2.104): a loop's result is applied δ after its measurement (0.12 s outer, 0.012 s inner);
  with compensation each loop solves from the state predicted across δ, without it the late result is
  flown shifted by δ.

The plant force is clip(U_ref(t) + δU(t), ±3 N).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ps_guidance.problems.yan import pendulum
from ps_guidance.realtime.ekf import ExtendedKalmanFilter
from ps_guidance.realtime.ltv_tracking import LtvTrackingQP, TrackingResult
from ps_guidance.realtime.pendulum_guidance import PendulumGuidanceProblem
from ps_guidance.realtime.receding import RecedingConfig, RecedingHorizonEngine

DEG = math.pi / 180.0
PROCESS_NOISE_VARIANCE = np.diag([0.0, 0.1, 0.0, 0.01])                         # Eq. 2.100
MEASUREMENT_VARIANCE = np.diag([0.0005, 1e-7, 0.06 * DEG ** 2, 3e-6 * DEG ** 2])  # Eq. 2.101, in rad
OUTER_DELAY = 0.12      # s, δτ1 (Sec. 2.4.3.6)
INNER_DELAY = 0.012     # s, δτ2
PENDULUM_STILL_DEG = 1.0    # |θ| below this from the settle time on (our threshold for "almost still")
CART_HOME_M = 0.05          # |x| below this from the settle time on ("return to the zero position")


@dataclass(frozen=True)
class PendulumCase:
    name: str
    points: int = 32
    duration_s: float = 10.0
    outer_period_s: float = 0.5
    inner_period_s: float = 0.05
    outer_delay_s: float = 0.0
    inner_delay_s: float = 0.0
    compensate: bool = True
    noise: bool = True
    inner_loop: bool = True
    seed: int = 0
    step_s: float = 0.002
    q_inner: tuple = (1.0, 1.0, 1.0, 1.0)      # inner-loop weights: not in the seed, same as the outer Q
    r_inner: float = 1.0
    p_final_inner: float = 10.0                 # terminal penalty of the inner QP (feasibility, see ltv_tracking)
    inner_solver: str = "daqp"
    noise_hold_s: float = 0.05                  # process-noise acceleration held this long (module docstring)
    preflight_first_plan: bool = True           # False: Eq. 2.104 literally at t = 0 (infeasible, docs/yan.md)
    description: str = ""


PENDULUM_CASES = {case.name: case for case in (
    PendulumCase("nominal", noise=False, description="no noise, no delay, 32 points (Fig. 2.5/2.7 without noise)"),
    PendulumCase("noisy", description="Eq. 2.100/2.101 noise with EKF, 32 points (Figs. 2.5-2.8)"),
    PendulumCase("delay-compensated", points=16, outer_delay_s=OUTER_DELAY, inner_delay_s=INNER_DELAY,
                 description="Eq. 2.104 delays 0.12/0.012 s, 16 points, state prediction (Figs. 2.9-2.12)"),
    PendulumCase("delay-uncompensated", points=16, outer_delay_s=OUTER_DELAY, inner_delay_s=INNER_DELAY,
                 compensate=False, description="Eq. 2.104 delays, 16 points, late plans flown as they are"),
    PendulumCase("delay-compensated-quiet", points=16, outer_delay_s=OUTER_DELAY, inner_delay_s=INNER_DELAY,
                 noise=False, description="Eq. 2.104 delays with prediction, no noise (the delay effect alone)"),
    PendulumCase("delay-uncompensated-quiet", points=16, outer_delay_s=OUTER_DELAY, inner_delay_s=INNER_DELAY,
                 compensate=False, noise=False, description="Eq. 2.104 delays without prediction, no noise"),
)}


@dataclass
class PendulumFlight:
    case: PendulumCase
    times: np.ndarray
    states: np.ndarray          # (n, 4) truth
    estimates: np.ndarray       # (n, 4) filter (= truth without noise)
    force: np.ndarray           # (n,) applied, N
    reference_force: np.ndarray  # (n,) outer-loop plan force, N
    outer_solve_times: np.ndarray
    outer_iterations: np.ndarray
    outer_statuses: list
    inner_solve_times: np.ndarray
    inner_failures: int
    outer_cold_time_s: float
    figures: dict = field(default_factory=dict)


def settle_time(times: np.ndarray, values: np.ndarray, threshold: float) -> float:
    """First time after which |values| stays below ``threshold`` (inf if it never does)."""
    outside = np.flatnonzero(np.abs(values) >= threshold)
    if outside.size == 0:
        return 0.0
    if outside[-1] == values.size - 1:
        return math.inf
    return float(times[outside[-1] + 1])


def fly_pendulum(case: PendulumCase) -> PendulumFlight:
    rng = np.random.default_rng(case.seed)
    dt = case.step_s
    n_steps = int(round(case.duration_s / dt))
    outer_every = int(round(case.outer_period_s / dt))
    inner_every = int(round(case.inner_period_s / dt))
    adapter = PendulumGuidanceProblem(case.points)
    engine = RecedingHorizonEngine(adapter, RecedingConfig(delay_s=case.outer_delay_s, compensate=case.compensate,
                                                           preflight_first_plan=case.preflight_first_plan))
    dynamics = pendulum.casadi_dynamics()
    qp = LtvTrackingQP(dynamics, case.points, np.diag(case.q_inner), [[case.r_inner]],
                       case.p_final_inner * np.eye(4), [-pendulum.MAX_FORCE], [pendulum.MAX_FORCE],
                       solver=case.inner_solver) if case.inner_loop else None

    x = np.array([0.0, 0.0, pendulum.INITIAL_ANGLE, 0.0])
    measurement_std = np.sqrt(np.diag(MEASUREMENT_VARIANCE))
    process_std = np.sqrt(np.diag(PROCESS_NOISE_VARIANCE))
    noise_every = max(1, int(round(case.noise_hold_s / dt)))
    acceleration_noise = np.zeros(4)

    def measure(state):
        return state + (rng.normal(0.0, measurement_std) if case.noise else 0.0)

    ekf = None
    if case.noise:
        ekf = ExtendedKalmanFilter(dynamics, PROCESS_NOISE_VARIANCE * case.noise_hold_s, MEASUREMENT_VARIANCE, measure(x),
                                   MEASUREMENT_VARIANCE.copy())
    inner_plans: list[tuple[float, float, TrackingResult]] = []    # (available_from, offset, result)
    inner_times, inner_failures = [], 0

    def reference(t):
        """Outer plan flown at t: (state, force) or None before the first plan."""
        plan = engine.flown_plan(t)
        if plan is None:
            return None
        values = plan.solution.phases[0].interpolate(t - plan.time_offset)
        state = np.array([float(np.asarray(values[n]).reshape(-1)[0]) for n in pendulum.STATE_NAMES])
        return state, float(np.clip(np.asarray(values[pendulum.CONTROL_NAME]).reshape(-1)[0],
                                    -pendulum.MAX_FORCE, pendulum.MAX_FORCE))

    def delta_force(t):
        for available, offset, result in reversed(inner_plans):
            if t >= available:
                return float(result.delta_control_at(t - offset)[0])
        return 0.0

    def applied_force(t):
        ref = reference(t)
        if ref is None:
            return 0.0, 0.0
        return float(np.clip(ref[1] + delta_force(t), -pendulum.MAX_FORCE, pendulum.MAX_FORCE)), ref[1]

    def inner_step(t, estimate):
        nonlocal inner_failures
        delay = case.inner_delay_s
        t_start = t + delay if case.compensate else t
        x_start = estimate
        if case.compensate and delay > 0.0:          # predict across δτ2 with the force being applied
            steps = max(1, int(round(delay / dt)))
            h = delay / steps
            for i in range(steps):
                u = applied_force(t + i * h)[0]
                x_start = _rk4(x_start, u, h)
        plan = engine.flown_plan(t_start)
        if plan is None:
            return
        t_end = plan.t_end
        if t_end - t_start < 1.0:
            return
        node_t = qp.node_times(t_start, t_end)
        values = plan.solution.phases[0].interpolate(node_t - plan.time_offset)
        x_ref = np.column_stack([values[n] for n in pendulum.STATE_NAMES])
        u_ref = np.clip(values[pendulum.CONTROL_NAME], -pendulum.MAX_FORCE, pendulum.MAX_FORCE)[:, None]
        result = qp.solve(t_start, t_end, x_ref, u_ref, x_start - x_ref[0])
        inner_times.append(result.solve_time_s)
        if not result.success:
            inner_failures += 1
            return
        offset = 0.0 if case.compensate else delay
        inner_plans.append((t + delay, offset, result))
        del inner_plans[:-3]

    times = np.arange(n_steps + 1) * dt
    states = np.empty((n_steps + 1, 4))
    estimates = np.empty((n_steps + 1, 4))
    force = np.empty(n_steps + 1)
    ref_force = np.empty(n_steps + 1)
    for i in range(n_steps + 1):
        t = times[i]
        if i % inner_every == 0 and ekf is not None and i > 0:
            ekf.update(measure(x))
        estimate = ekf.x.copy() if ekf is not None else x.copy()
        if i % outer_every == 0 and i < n_steps:
            if i == 0:
                engine.initialize_vector(t, estimate)
            else:
                engine.replan_vector(t, estimate)
        if qp is not None and i % inner_every == 0 and i < n_steps:
            inner_step(t, estimate)
        u, u_ref = applied_force(t)
        states[i], estimates[i], force[i], ref_force[i] = x, estimate, u, u_ref
        if i == n_steps:
            break
        x = _rk4(x, u, dt)
        if case.noise:
            if i % noise_every == 0:
                acceleration_noise = rng.normal(0.0, process_std)
            x = x + dt * acceleration_noise
        if ekf is not None:
            ekf.predict(np.array([u]), dt)

    records = engine.records
    flight = PendulumFlight(
        case=case, times=times, states=states, estimates=estimates, force=force, reference_force=ref_force,
        outer_solve_times=np.array([r.solve_time_s for r in records[1:]]),
        outer_iterations=np.array([r.iterations for r in records[1:]]),
        outer_statuses=[r.status.name for r in records], inner_solve_times=np.array(inner_times),
        inner_failures=inner_failures, outer_cold_time_s=records[0].solve_time_s)
    flight.figures = pendulum_figures(flight)
    return flight


def _rk4(x, u, h):
    f = pendulum.derivative
    k1 = f(0.0, x, u)
    k2 = f(0.0, x + 0.5 * h * k1, u)
    k3 = f(0.0, x + 0.5 * h * k2, u)
    k4 = f(0.0, x + h * k3, u)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def pendulum_figures(flight: PendulumFlight) -> dict:
    """The figures Yan describes, from one flight (JSON-ready)."""
    t, s = flight.times, flight.states
    first_plan = np.flatnonzero(np.abs(flight.reference_force) > 0)
    u0 = float(flight.force[first_plan[0]]) if first_plan.size else 0.0
    statuses = {}
    for name in flight.outer_statuses:
        statuses[name] = statuses.get(name, 0) + 1
    med = (lambda a: float(np.median(a)) if len(a) else None)
    finite = (lambda v: None if not math.isfinite(v) else v)
    q = np.asarray(flight.case.q_inner)
    running = 0.5 * (np.sum(q * s ** 2, axis=1) + pendulum.R_WEIGHT * flight.force ** 2)
    cost = float(np.sum(0.5 * (running[1:] + running[:-1]) * np.diff(t)))
    return {
        "case": flight.case.name, "points": flight.case.points,
        "initial_force_N": u0,
        "min_force_N": float(flight.force.min()), "max_force_N": float(flight.force.max()),
        "pendulum_settle_s": finite(settle_time(t, np.degrees(s[:, 2]), PENDULUM_STILL_DEG)),
        "cart_settle_s": finite(settle_time(t, s[:, 0], CART_HOME_M)),
        "achieved_cost": cost,
        "max_abs_theta_first_2s_deg": float(np.degrees(np.max(np.abs(s[t <= 2.0, 2])))),
        "max_abs_theta_after_3s_deg": float(np.degrees(np.max(np.abs(s[t >= 3.0, 2])))),
        "max_abs_x_after_6s_m": float(np.max(np.abs(s[t >= 6.0, 0]))),
        "min_theta_deg": float(np.degrees(s[:, 2].min())), "min_x_m": float(s[:, 0].min()),
        "final_state": [float(v) for v in s[-1]],
        "outer_updates": len(flight.outer_statuses), "outer_status_counts": statuses,
        "outer_cold_solve_s": flight.outer_cold_time_s,
        "outer_warm_solve_median_s": med(flight.outer_solve_times),
        "outer_warm_solve_max_s": float(flight.outer_solve_times.max()) if flight.outer_solve_times.size else None,
        "outer_iterations_median": med(flight.outer_iterations),
        "inner_updates": int(flight.inner_solve_times.size), "inner_failures": flight.inner_failures,
        "inner_solve_median_s": med(flight.inner_solve_times),
        "max_estimate_error": [float(v) for v in np.max(np.abs(flight.estimates - s), axis=0)],
        "thresholds": {"pendulum_still_deg": PENDULUM_STILL_DEG, "cart_home_m": CART_HOME_M},
    }


def costate_check(points: int = 32) -> dict:
    """Yan Fig. 2.6: the outer-loop control against the minimum-principle law (Eqs. 2.102–2.103 with the
    1.5/L correction) at the nodes, costates from the LGL multipliers (covector mapping + closure)."""
    from ps_guidance.solve import Solver
    from ps_guidance.transcription import transcribe

    solution = Solver(transcribe(pendulum.setup(), points=points)).solve()
    phase = solution.phase()
    force = phase.controls[pendulum.CONTROL_NAME]
    law = pendulum.costate_control(phase.states["theta"], phase.costates["v"], phase.costates["omega"])
    # the misprinted factor 1.5·L instead of 1.5/L, for the record
    c = pendulum.CART_MASS + pendulum.POLE_MASS - 0.75 * pendulum.POLE_MASS * np.cos(phase.states["theta"]) ** 2
    printed = np.clip(-(phase.costates["v"] + 1.5 * pendulum.LENGTH * np.cos(phase.states["theta"])
                        * phase.costates["omega"]) / c, -pendulum.MAX_FORCE, pendulum.MAX_FORCE)
    return {"points": points, "success": solution.success, "objective": solution.objective,
            "max_abs_error_N": float(np.max(np.abs(force - law))),
            "max_abs_error_printed_factor_N": float(np.max(np.abs(force - printed))),
            "saturated_nodes": int(np.sum(np.abs(force) > pendulum.MAX_FORCE - 1e-6)),
            "times": phase.time, "force": force, "law": law}


__all__ = ["PendulumCase", "PENDULUM_CASES", "PendulumFlight", "fly_pendulum", "costate_check", "settle_time",
           "pendulum_figures"]
