"""Guidance laws of Yan's (2006) scenarios as guidance_node runs them (no ROS: the node only adapts them).

* :class:`SlewEngine` -- the NPSAT1 time-optimal magnetic slew (Sec. 3.3) flown closed loop with a
  **shrinking horizon** to the target attitude. Pre-flight: the free-t0 optimum (Yan's benchmark NLP,
  :func:`ps_guidance.problems.yan.npsat1_slew.setup`, 32 points) fixes the start time, and the flight NLP is
  solved from rest there. In flight: warm re-solves of the fixed-t0, free-tf real-time NLP of the start-time
  study (:class:`ps_guidance.yan.slew_study.RealTimeSlew`: 4 × 8 points, control jumps at the knots, free
  q4(tf), its cold and warm IPOPT options; built once) from the measured state (t0 = now, x(t0) = measured,
  X(tf) = the target at rest), the remainder of the previous plan shifted onto the new window as the warm
  start (primal and dual), a cold retry from the same guess if the warm one fails. **Delay compensation**
  (as the launch engine's): with a latency (fixed, or measured from the states answered while the last
  re-plans ran) the plan starts that much later, from the measured state propagated across it with the
  guidance model and the dipoles being flown; until then the previous plan is flown. A re-solve that fails,
  or converges to a slew ending much later than the plan in force (another local-minimum branch), keeps that
  plan (FALLBACK_PREVIOUS_PLAN). Inside the last ``terminal_s`` of the plan it stops re-planning and flies the
  plan to its end (``cutoff_time`` = planned tf), as the launch engine cuts off near insertion: the NLP has a
  30-s minimum duration and a few seconds of bang-bang left gain nothing from a re-solve. Commands: the three
  dipoles (the plan's mean over the actuator's hold, :class:`SlewLaw`) and the planned attitude (body ->
  inertial, Hamilton).
* :class:`MagneticLaw` -- the pseudospectral LQ law of Sec. 3.4 (:func:`ps_guidance.yan.stabilization.ps_gain`)
  on the eccentric orbit: at every update (``period_s``, 50 s) the gain over a one-orbit horizon from the
  measured librations, the dipole m = K x + k_f − m̄ clipped to ±30 A m² and held until the next update
  (the offline ZOH of :func:`~ps_guidance.yan.stabilization.fly_stabilization`).
* :class:`PendulumEstimator` -- the continuous-discrete EKF of the offline study
  (:mod:`ps_guidance.yan.pendulum_flight`: Eq. 2.100 process density, Eq. 2.101 measurement variances) on
  the measured pendulum states, predicted between states with the force the cart was actually given
  (including the inner-loop actuation delay).

Quaternions on the wire are Hamilton (x, y, z, w) body -> inertial; Yan's slew quaternion q1..q4 (scalar
last, body w.r.t. the orbit frame, R_bo of Eq. 3.17) is the Hamilton quaternion of body -> orbit, so the
body -> inertial rotation is R_io R_ob with R_io the orbit axes in the inertial frame (X to the ascending
node, Ω = 0).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ps_guidance.models.attitude import quaternion_from_matrix
from ps_guidance.realtime.types import IDENTITY_QUATERNION, Command, CommandStatus, MeasuredState, PlanSnapshot

DIPOLE_KEYS = ("dipole_x[A*m^2]", "dipole_y[A*m^2]", "dipole_z[A*m^2]")


def _continuous(q: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """q or −q, whichever is nearer the previous command (the message promises no sign flips)."""
    return -q if previous is not None and float(q @ previous) < 0.0 else q


def _extras(state: MeasuredState, keys) -> np.ndarray:
    missing = [k for k in keys if k not in state.extra]
    if missing:
        raise KeyError(f"measured state has no {missing} in extra (has {sorted(state.extra)})")
    return np.array([state.extra[k] for k in keys], dtype=float)


# ---- NPSAT1 slew -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SlewPlan:
    plan_id: int
    solution: object            # ps_guidance.solve.Solution (t0, tf in orbit time)
    snapshot: PlanSnapshot
    status: CommandStatus
    reason: str

    @property
    def t0(self) -> float:
        return float(self.solution.phases[0].t0)

    @property
    def cutoff_time(self) -> float:
        return float(self.solution.phases[0].tf)


@dataclass(frozen=True)
class SlewRecord:
    time: float
    status: CommandStatus
    solver_status: str
    iterations: int
    solve_time_s: float
    wall_time_s: float
    planned_tf: float
    solved: bool = True
    deadline_missed: bool = False
    latency_s: float = 0.0              # mission time the plan was predicted across (delay compensation)
    measured_latency_s: float | None = None   # mission time seen by command_at while this re-plan ran


class SlewEngine:
    """See the module docstring. ``initialize``/``replan``/``command_at``/``current_plan``/``records`` as the
    other engines, plus ``replan_wanted(t)`` (False in the terminal phase).

    points : LGL points of the in-flight NLP in total, as segments of ``segment_points``
        (:class:`ps_guidance.yan.slew_study.RealTimeSlew`: 32 = 4 × 8, controls free to jump at the knots,
        q4(tf) free). Why segments: one dense 32-point segment costs 8–11 ms per IPOPT iteration, 4 × 8
        about 2 ms (docs/yan.md §2).
    latency_s : delay compensation. A number: every plan starts that much mission time after its state, from
        the state predicted across it with the guidance model and the dipoles of the plan being flown
        (the vehicle flies them while the solve runs). ``"measured"`` (default): the largest mission-time
        latency of the last ``latency_window`` re-plans, measured as the latest time ``command_at`` was
        asked for while each re-plan ran, minus its state's time. In lockstep the simulator waits for the
        answer, nothing is asked during a solve, the measured latency is 0 and no prediction is made.
    warm_max_iter, cold_max_iter, cold_retry : IPOPT caps of the warm re-solve and of its cold retry.
    branch_guard_s, branch_guard_fraction : a converged re-plan ending later than the plan in force by more
        than ``branch_guard_s`` + ``branch_guard_fraction`` × its time to go is another branch, not flown.
    """

    STATE_KEYS = ("w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]")

    def __init__(self, points: int = 32, terminal_s: float = 40.0, max_duration_s: float = 1200.0,
                 latency_s: float | str = "measured", segment_points: int | None = None,
                 prediction_step_s: float = 0.25, latency_window: int = 3, warm_max_iter: int = 300,
                 cold_max_iter: int = 600, cold_retry: bool = True, branch_guard_s: float = 2.0,
                 branch_guard_fraction: float = 0.02):
        from ps_guidance.problems.yan import npsat1_slew
        from ps_guidance.solve import Solver
        from ps_guidance.transcription import Mesh, transcribe
        from ps_guidance.yan.slew_study import REAL_TIME_POINTS, RealTimeSlew

        if not (latency_s == "measured" or (isinstance(latency_s, (int, float)) and latency_s >= 0.0)):
            raise ValueError(f"latency_s must be 'measured' or a non-negative number of seconds, not {latency_s!r}")
        self.slew = npsat1_slew
        self.points = int(points)
        segment_points = int(segment_points or REAL_TIME_POINTS)
        if self.points < segment_points or self.points % segment_points:
            raise ValueError(f"points ({self.points}) must be a multiple of segment_points ({segment_points})")
        segments = self.points // segment_points
        # the fixed-t0 window re-solved in flight (the real-time study's segmented NLP and warm options), and
        # the free-t0 32-point benchmark for the pre-flight plan (Yan's optimum, 231.41 s)
        self.realtime = RealTimeSlew(points=segment_points, segments=segments)
        self.problem, self.mesh, self.solver = self.realtime.problem, self.realtime.mesh, self.realtime.solver
        free = npsat1_slew.setup()
        self.preflight_solver = Solver(transcribe(free, Mesh.uniform(free, 32, 1)))
        self.terminal_s = float(terminal_s)
        self.max_duration_s = float(max_duration_s)
        self.min_duration_s = float(self.problem.phases[0].min_duration or 0.0)
        self.latency_s = latency_s
        self.latency_window = int(latency_window)
        self.prediction_step_s = float(prediction_step_s)
        self.warm_max_iter, self.cold_max_iter = int(warm_max_iter), int(cold_max_iter)
        self.cold_retry = bool(cold_retry)
        self.branch_guard_s, self.branch_guard_fraction = float(branch_guard_s), float(branch_guard_fraction)
        self.records: list[SlewRecord] = []
        self.optimum_figures: dict | None = None
        self._plan: SlewPlan | None = None
        self._previous: SlewPlan | None = None    # flown until the current plan's start (delay compensation)
        self._engaged = False             # a plan from a measured state exists (not just the pre-flight one)
        self._next_id = 1
        self._last_attitude: np.ndarray | None = None
        self._latest_asked = -math.inf    # latest mission time command_at was called with (any thread)

    @property
    def current_plan(self) -> SlewPlan | None:
        return self._plan

    def expected_latency_s(self) -> float:
        """Mission time the next plan is predicted across (see ``latency_s``)."""
        if self.latency_s != "measured":
            return float(self.latency_s)
        measured = [r.measured_latency_s for r in self.records if r.measured_latency_s is not None]
        return max(measured[-self.latency_window:], default=0.0)

    # -- planning ---------------------------------------------------------------------------------------
    def initialize(self, state: MeasuredState | None = None) -> PlanSnapshot:
        """Pre-flight: the free-t0 optimum (Yan's benchmark, 32 points) fixes the start time, then the flight
        NLP is solved from rest at that start (seeded with the benchmark plan, linearly between its nodes,
        and the real-time study's cold multi-start; the shorter slew is kept): the first plan, already on the
        flight mesh, so the first re-plan warm-starts from a plan of the same NLP (the 32-point benchmark
        shifted onto the 4 x 8 mesh landed on a 239.9-s branch; this seed gives 232.80 s)."""
        from ps_guidance.yan.slew_study import slew_time

        started = time.perf_counter()
        benchmark = self.preflight_solver.solve()
        if not benchmark.success:
            raise RuntimeError(f"pre-flight slew optimum failed: {benchmark.summary()}")
        phase = benchmark.phases[0]
        t0, tf = float(phase.t0), float(phase.tf)
        self.optimum_figures = {"slew_time_s": tf - t0, "start_s": t0, "iterations": benchmark.iterations,
                                "solve_time_s": benchmark.solve_time_s}
        initial, _ = self.slew.end_conditions()
        self.solver.fix_initial_state("slew", initial)
        self.realtime.set_start(t0)
        # The benchmark's controls are bang-bang: its degree-31 interpolant rings between nodes, so the seed
        # is read linearly between them (as the commands are).
        seed = self._linear_guess(benchmark, (t0, tf), None)
        candidates = [self.solver.solve(seed, warm=False, costates=False)]
        cold, _ = self.realtime.cold(t0, costates=False)
        candidates.append(cold)
        converged = [c for c in candidates if c is not None and c.success]
        if not converged:
            raise RuntimeError(f"pre-flight slew plan on the flight mesh failed: {candidates[0].summary()}")
        solution = min(converged, key=slew_time)
        self.optimum_figures.update(flight_mesh_slew_time_s=slew_time(solution),
                                    flight_mesh_preflight_wall_s=time.perf_counter() - started)
        self._plan = self._make_plan(solution, CommandStatus.OK, "", 0)
        self._record(t0, CommandStatus.OK, solution, started)
        return self._plan.snapshot

    def replan_wanted(self, t: float) -> bool:
        return self._plan is None or not self._engaged or self._plan.cutoff_time - t > self.terminal_s

    def predict(self, t: float, x: np.ndarray, t_target: float) -> np.ndarray:
        """Delay compensation: the guidance model (RK4) from (t, x) to ``t_target`` under the dipoles that
        ``command_at`` gives, i.e. those of the plan being flown while the re-plan runs."""
        span = float(t_target) - float(t)
        if span <= 0.0:
            return np.array(x, float)
        steps = max(1, int(math.ceil(span / self.prediction_step_s)))
        h = span / steps

        def f(tk, xk):
            m = self._dipoles_at(tk)
            wdot, qdot = self.slew.rates(tk, xk[:3], xk[3:7], m)
            return np.array([*wdot, *qdot], float)

        x = np.array(x, float)
        for k in range(steps):
            tk = t + k * h
            k1 = f(tk, x)
            k2 = f(tk + 0.5 * h, x + 0.5 * h * k1)
            k3 = f(tk + 0.5 * h, x + 0.5 * h * k2)
            k4 = f(tk + h, x + h * k3)
            x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return x

    def replan(self, state: MeasuredState, wall_budget_s: float | None = None) -> PlanSnapshot:
        from ps_guidance.realtime.horizon import shifted_guess

        started = time.perf_counter()
        t_state = float(state.time)
        latency = self.expected_latency_s()
        t = t_state + latency
        x = self.predict(t_state, _extras(state, self.STATE_KEYS), t)
        # The dynamics keep |q| and the target has |q| = 1: a measured norm off by 1e-7 makes the window
        # infeasible (measured: IPOPT "Infeasible_Problem_Detected" from a plan's own interpolated state).
        x[3:7] /= np.linalg.norm(x[3:7])
        solver, mesh = self.solver, self.mesh
        solver.fix_initial_state("slew", dict(zip(self.slew.STATE_NAMES, map(float, x))))
        solver.set_time("slew", t0=t, tf=(t + self.min_duration_s, t + self.max_duration_s))
        good = self._plan.solution
        # the remainder of the plan being flown, on the new window (primal and dual). Reading the node values
        # linearly between the old nodes instead (as the pre-flight seed is) was tried: no better
        # (offline 1-s lockstep, 10-s period: 237 s, 0.83 deg against 235 s, 0.33 deg).
        guess = shifted_guess(good, mesh, {"slew": (t, max(float(good.phases[0].tf), t + self.min_duration_s))})
        # Warm first (the real-time study's options); if that fails (IPOPT's restoration declaring the window
        # infeasible from a state the truth has drifted to, or the iteration cap), ``cold_retry`` re-solves
        # from the same guess with the cold options. Measured over DDS in lockstep (10-s period): with the
        # retry 235.2 s, 0.13 deg, 3.0e-3 deg/s, re-plan median 0.15 s / max 1.9 s; without it 234.7 s,
        # 0.32 deg, 7.6e-3 deg/s, 0.10 s / 0.52 s.
        # A converged plan that ends much later than the one being flown is another local minimum (the
        # slew-time landscape has crossing branches, docs/yan.md §2), not a correction of the drift: it is
        # not flown, and the plan in force continues (measured offline, 10-s period: a 22-s-longer branch
        # accepted at 63 s to go gave a 257-s slew; flying on gave 234 s).
        flown_tf = float(good.phases[0].tf)
        allowed_tf = flown_tf + self.branch_guard_s + self.branch_guard_fraction * max(flown_tf - t, 0.0)
        solution, rejected = None, None
        attempts = ((True, self.warm_max_iter), (False, self.cold_max_iter))[:2 if self.cold_retry else 1]
        for warm, max_iter in attempts:
            remaining = None if wall_budget_s is None else wall_budget_s - (time.perf_counter() - started)
            if remaining is not None and remaining <= 1e-3 and solution is not None:
                break
            solution = solver.solve(guess, warm=warm, max_iter=max_iter, costates=False,
                                    max_wall_time=None if remaining is None else max(remaining, 1e-3))
            if solution.success and float(solution.phases[0].tf) > allowed_tf:
                rejected, solution = solution, None
                continue
            if solution.success:
                break
        if solution is None:            # only longer branches converged
            solution = rejected
            why = (f"re-solve converged to a slew ending {float(rejected.phases[0].tf) - flown_tf:.1f} s later "
                   f"(another branch): flying plan {self._plan.plan_id}")
        else:
            why = None
        if solution.success and why is not None:
            self._plan = replace(self._plan, status=CommandStatus.FALLBACK_PREVIOUS_PLAN, reason=why)
            measured = max(self._latest_asked - t_state, 0.0)
            self._record(t_state, CommandStatus.FALLBACK_PREVIOUS_PLAN, solution, started, latency=latency,
                         measured=measured)
            return replace(self._plan.snapshot, status=CommandStatus.FALLBACK_PREVIOUS_PLAN)
        measured = max(self._latest_asked - t_state, 0.0)
        if solution.success:
            self._previous = self._plan if self._engaged else None
            self._plan = self._make_plan(solution, CommandStatus.OK, "", state.sequence)
            self._engaged = True
            self._record(t_state, CommandStatus.OK, solution, started, latency=latency, measured=measured)
            return self._plan.snapshot
        reason = f"re-solve {solution.status.value} ({solution.return_status}): flying plan {self._plan.plan_id}"
        self._plan = replace(self._plan, status=CommandStatus.FALLBACK_PREVIOUS_PLAN, reason=reason)
        self._record(t_state, CommandStatus.FALLBACK_PREVIOUS_PLAN, solution, started, deadline=
                     solution.status.value == "TIME_LIMIT", latency=latency, measured=measured)
        return replace(self._plan.snapshot, status=CommandStatus.FALLBACK_PREVIOUS_PLAN)

    # -- commands -----------------------------------------------------------------------------------------
    def attitude_body_to_inertial(self, t: float, q_orbit: np.ndarray) -> np.ndarray:
        """Hamilton (x, y, z, w) body -> inertial of Yan's q (body w.r.t. the orbit frame) at orbit time t."""
        from ps_guidance.problems.yan import magnetic

        s = self.slew
        r_oe = np.array(magnetic.inertial_to_orbit(s.ORBIT_RATE * t, s.INCLINATION, s.RAAN))
        r_bo = np.array(magnetic.orbit_to_body(*(q_orbit / np.linalg.norm(q_orbit))))
        return quaternion_from_matrix(r_oe.T @ r_bo.T)

    def _flown_at(self, t: float) -> SlewPlan | None:
        """The plan in force at mission time t: a plan predicted across its latency starts after its
        state, and until then the vehicle flies the previous one."""
        plan, previous = self._plan, self._previous
        if plan is not None and previous is not None and t < plan.t0 and t <= previous.cutoff_time:
            return previous
        return plan

    def _dipoles_at(self, t: float, plan: SlewPlan | None = None, hold_s: float | None = None) -> np.ndarray:
        """The plan's dipoles at t; with ``hold_s``, their mean over [t, t + hold_s] (clipped to the plan's end).

        Controls are piecewise linear between the nodes: the degree-7/31 interpolant of a bang-bang control
        rings between nodes (measured with 32 points: the closed loop drifted to a 270-s slew, 1.1 deg short).
        On the segmented mesh a knot time appears twice (the control jump). Why the mean: the actuator holds
        each command until the next state (1 s in the demo); holding the value at t instead of the mean
        doubled the truth's drift from the plan over a 10-s re-plan period (measured: 7.4e-4 against
        3.3e-4 rad/s in w3 from a bag's state 121 to 131)."""
        plan = plan or self._flown_at(t)
        phase = plan.solution.phases[0]
        lo, hi = float(phase.t0), plan.cutoff_time
        t0 = min(max(float(t), lo), hi)
        t1 = min(max(t0 + (hold_s or 0.0), lo), hi)
        if t1 > t0:
            grid = np.linspace(t0, t1, 33)
            values = [np.trapezoid(np.interp(grid, phase.time, phase.controls[n]), grid) / (t1 - t0)
                      for n in self.slew.CONTROL_NAMES]
        else:
            values = [float(np.interp(t0, phase.time, phase.controls[n])) for n in self.slew.CONTROL_NAMES]
        return np.clip(values, -self.slew.MAX_DIPOLE, self.slew.MAX_DIPOLE)

    def command_at(self, t: float, hold_s: float | None = None) -> Command:
        """The command at mission time t; ``hold_s``: the actuator holds it that long (see ``_dipoles_at``)."""
        self._latest_asked = max(self._latest_asked, float(t))
        plan = self._flown_at(t)
        if plan is None:
            return Command(time=float(t), status=CommandStatus.WAITING, thrust=0.0,
                           thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=IDENTITY_QUATERNION,
                           reason="no plan yet", controls={k: 0.0 for k in DIPOLE_KEYS})
        phase = plan.solution.phases[0]
        tf = plan.cutoff_time
        t_eval = min(max(float(t), float(phase.t0)), tf)
        values = phase.interpolate(np.array([t_eval]))
        dipoles = self._dipoles_at(t, plan, hold_s)
        q = np.array([float(np.asarray(values[n]).reshape(-1)[0]) for n in self.slew.QUATERNION_NAMES])
        attitude = _continuous(self.attitude_body_to_inertial(t_eval, q), self._last_attitude)
        self._last_attitude = attitude
        status, reason = plan.status, plan.reason
        if t >= tf - 1e-9:
            status, reason, dipoles = CommandStatus.CUTOFF, f"slew complete (planned end {tf:.3f} s)", np.zeros(3)
        return Command(time=float(t), status=status, thrust=0.0, thrust_direction=np.array([1.0, 0.0, 0.0]),
                       attitude=attitude, reason=reason, plan_id=plan.plan_id, plan_age=float(t - plan.t0),
                       state_sequence=plan.snapshot.state_sequence, cutoff_time=tf,
                       controls={k: float(v) for k, v in zip(DIPOLE_KEYS, dipoles)})

    # -- internals --------------------------------------------------------------------------------------
    def _linear_guess(self, solution, window: tuple[float, float], dual_densities):
        """``solution``'s node values read linearly between its nodes at the flight mesh's nodes on
        ``window`` (the start of which may lie inside the solution: the shrinking-horizon remainder)."""
        from ps_guidance.solve import Guess, PhaseGuess

        phase = solution.phases[0]
        nodes = window[0] + (window[1] - window[0]) * self.mesh["slew"].collocation_fractions
        read = {n: np.interp(nodes, phase.time, v) for n, v in {**phase.states, **phase.controls}.items()}
        return Guess(self.mesh, {"slew": PhaseGuess(float(window[0]), float(window[1]),
                                                    {n: read[n] for n in self.slew.STATE_NAMES},
                                                    {n: read[n] for n in self.slew.CONTROL_NAMES}, dual_densities)},
                     {}, {})

    def _make_plan(self, solution, status, reason, sequence) -> SlewPlan:
        s = self.slew
        phase = solution.phases[0]
        snapshot = PlanSnapshot(
            plan_id=self._next_id, status=status, problem=s.NAME, solver_status=solution.status.value,
            iterations=solution.iterations, solve_time=solution.solve_time_s, objective=solution.objective,
            max_defect=solution.max_defect,
            state_names=tuple(f"{n}[{'rad/s' if n.startswith('w') else '-'}]" for n in s.STATE_NAMES),
            control_names=DIPOLE_KEYS, times=np.asarray(phase.time, float),
            states=np.column_stack([phase.states[n] for n in s.STATE_NAMES]),
            controls=np.column_stack([phase.controls[n] for n in s.CONTROL_NAMES]), state_sequence=sequence)
        plan = SlewPlan(self._next_id, solution, snapshot, status, reason)
        self._next_id += 1
        return plan

    def _record(self, t, status, solution, started, deadline=False, latency=0.0, measured=None) -> None:
        self.records.append(SlewRecord(float(t), CommandStatus(status), solution.status.value, solution.iterations,
                                       solution.solve_time_s, time.perf_counter() - started,
                                       float(solution.phases[0].tf), True, bool(deadline), float(latency),
                                       None if measured is None else float(measured)))


class SlewLaw:
    """The slew engine as a guidance law: the command at the state's time from the current plan."""

    def __init__(self, engine: SlewEngine):
        self.engine = engine
        self.hold_s: float | None = None          # measured spacing of the states (the actuator's hold)
        self._last_time: float | None = None

    def command(self, state: MeasuredState) -> Command:
        t = float(state.time)
        if self._last_time is not None and t > self._last_time:
            self.hold_s = t - self._last_time
        self._last_time = t if self._last_time is None else max(self._last_time, t)
        return replace(self.engine.command_at(t, self.hold_s), state_sequence=state.sequence,
                       phase_index=state.phase_index)


# ---- magnetic stabilisation --------------------------------------------------------------------------
class MagneticLaw:
    """See the module docstring. ``command(state)`` needs the extras phi/theta/psi[rad], w1..w3[rad/s]."""

    STATE_KEYS = ("phi[rad]", "theta[rad]", "psi[rad]", "w1[rad/s]", "w2[rad/s]", "w3[rad/s]")

    def __init__(self, case: int = 1, eccentricity: float = 0.1, points: int = 30, period_s: float = 50.0,
                 feedforward: bool = True):
        from ps_guidance.problems.yan import magnetic_stabilization as mst

        self.mst = mst
        self.orbit = mst.Orbit.perigee_altitude(mst.PERIGEE_ALTITUDE, eccentricity)
        self.inertia = mst.INERTIA_CASES[case]
        self.points, self.period_s, self.feedforward = points, float(period_s), feedforward
        self.update_time: float | None = None
        self.dipole = np.zeros(3)
        self.updates = 0
        self.law_times_s: list[float] = []
        self._last_attitude: np.ndarray | None = None

    def warm_up(self) -> float:
        """One law evaluation before flight (imports, first-call costs), so the first state is answered within a
        real-time cycle; returns its wall time, s. Changes nothing the flight uses."""
        started = time.perf_counter()
        _, _, rate, _ = self.orbit.at(0.0)
        self.dipole_at(0.0, np.array([0.0, 0.0, 0.0, 0.0, -float(rate), 0.0]))
        return time.perf_counter() - started

    def dipole_at(self, t: float, y: np.ndarray) -> np.ndarray:
        """PS law over one orbit from the plant state y (angles, inertial rates): m − m̄, clipped."""
        from ps_guidance.yan.stabilization import libration_state, ps_gain

        x = libration_state(t, y, self.orbit)
        K, k_f = ps_gain(self.orbit, self.inertia, t, self.orbit.period, self.points, feedforward=self.feedforward)
        u = K @ x + k_f
        if self.feedforward:
            u = u - self.mst.feedforward_dipole(self.orbit, self.inertia, t)[0]
        return np.clip(u, -self.mst.MAX_DIPOLE, self.mst.MAX_DIPOLE)

    def target_attitude(self, t: float) -> np.ndarray:
        """Body axes on the orbit axes (zero librations), body -> inertial: the attitude the law regulates to."""
        from ps_guidance.problems.yan import magnetic

        _, f, _, _ = self.orbit.at(t)
        r_oe = np.array(magnetic.inertial_to_orbit(float(f), self.mst.MAGNETIC_INCLINATION, 0.0))
        return _continuous(quaternion_from_matrix(r_oe.T), self._last_attitude)

    def command(self, state: MeasuredState) -> Command:
        t = float(state.time)
        if self.update_time is None or t >= self.update_time + self.period_s - 1e-6:
            started = time.perf_counter()
            self.dipole = self.dipole_at(t, _extras(state, self.STATE_KEYS))
            self.law_times_s.append(time.perf_counter() - started)
            self.update_time = t
            self.updates += 1
        self._last_attitude = self.target_attitude(t)
        return Command(time=t, status=CommandStatus.OK, thrust=0.0, thrust_direction=np.array([1.0, 0.0, 0.0]),
                       attitude=self._last_attitude, plan_id=self.updates, plan_age=t - self.update_time,
                       state_sequence=state.sequence, phase_index=state.phase_index,
                       controls={k: float(v) for k, v in zip(DIPOLE_KEYS, self.dipole)})


# ---- pendulum EKF ------------------------------------------------------------------------------------
class PendulumEstimator:
    """EKF on the pendulum's measured states (see the module docstring). ``note_force(t, U)``: the cart gets
    force U from mission time t on (the command answering a state, after the actuation delay)."""

    def __init__(self, keys, step_s: float = 0.002, noise_hold_s: float = 0.05):
        from ps_guidance.problems.yan import pendulum
        from ps_guidance.yan.pendulum_flight import MEASUREMENT_VARIANCE, PROCESS_NOISE_VARIANCE

        self.keys = tuple(keys)
        self.dynamics = pendulum.casadi_dynamics()
        # the offline study's model: held accelerations of variance Q_dyn as white noise of density Q_dyn·hold
        self.process_density = PROCESS_NOISE_VARIANCE * noise_hold_s
        self.measurement_variance = MEASUREMENT_VARIANCE
        self.step_s = float(step_s)
        self.ekf = None
        self.time: float | None = None
        self.forces: list[tuple[float, float]] = [(-math.inf, 0.0)]

    def note_force(self, t_from: float, force: float) -> None:
        self.forces.append((float(t_from), float(force)))
        del self.forces[:-4]

    def _force(self, t: float) -> float:
        for t_from, force in reversed(self.forces):
            if t >= t_from - 1e-12:
                return force
        return self.forces[0][1]

    def filter(self, state: MeasuredState) -> MeasuredState:
        """The state with its extras replaced by the filtered estimate (unusable states pass unchanged)."""
        if state.invalid_reason() is not None or any(k not in state.extra for k in self.keys) \
                or (self.time is not None and state.time <= self.time):
            return state
        from ps_guidance.realtime.ekf import ExtendedKalmanFilter

        z = np.array([state.extra[k] for k in self.keys])
        if self.ekf is None:
            self.ekf = ExtendedKalmanFilter(self.dynamics, self.process_density, self.measurement_variance, z,
                                            self.measurement_variance.copy())
        else:
            t = self.time
            while t < state.time - 1e-12:
                dt = min(self.step_s, state.time - t)
                self.ekf.predict(np.array([self._force(t + 0.5 * dt)]), dt)
                t += dt
            self.ekf.update(z)
        self.time = float(state.time)
        extra = dict(state.extra)
        extra.update({k: float(v) for k, v in zip(self.keys, self.ekf.x)})
        return replace(state, extra=extra)


__all__ = ["SlewEngine", "SlewLaw", "SlewPlan", "MagneticLaw", "PendulumEstimator", "DIPOLE_KEYS"]
