"""Guidance laws of Yan's (2006) scenarios as guidance_node runs them (no ROS: the node only adapts them).

* :class:`SlewEngine` -- the NPSAT1 time-optimal magnetic slew (Sec. 3.3) flown closed loop with a
  **shrinking horizon** to the target attitude: a pre-flight free-t0 optimum (Yan's benchmark NLP,
  :func:`ps_guidance.problems.yan.npsat1_slew.setup`), then warm re-solves of the fixed-t0, free-tf NLP of
  the same problem (built once, as the start-time study of :mod:`ps_guidance.yan.slew_study` does) from the
  measured state (t0 = now, x(t0) = measured, X(tf) = the target at rest), the remainder of the previous plan
  shifted onto the new window as the warm start (primal and dual). Inside the last ``terminal_s`` of the plan it stops
  re-planning and flies the plan to its end (``cutoff_time`` = planned tf), as the launch engine cuts off
  near insertion: the NLP has a 30-s minimum duration and a few seconds of bang-bang left gain nothing from
  a re-solve. Commands: the three dipoles and the planned attitude (body -> inertial, Hamilton).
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


class SlewEngine:
    """See the module docstring. ``initialize``/``replan``/``command_at``/``current_plan``/``records`` as the
    other engines, plus ``replan_wanted(t)`` (False in the terminal phase)."""

    STATE_KEYS = ("w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]")

    def __init__(self, points: int = 32, terminal_s: float = 40.0, max_duration_s: float = 1200.0):
        from ps_guidance.problems.yan import npsat1_slew
        from ps_guidance.solve import Solver, WarmStartOptions
        from ps_guidance.transcription import Mesh, transcribe

        self.slew = npsat1_slew
        self.points = points
        # the fixed-t0 window re-solved in flight (one 32-point segment, as the offline study), and the
        # free-t0 benchmark for the pre-flight plan
        self.problem = npsat1_slew.setup(t0=npsat1_slew.START_GUESS)
        self.mesh = Mesh.uniform(self.problem, points, 1)
        self.solver = Solver(transcribe(self.problem, self.mesh), warm_options=WarmStartOptions.real_time())
        free = npsat1_slew.setup()
        self.preflight_solver = Solver(transcribe(free, Mesh.uniform(free, points, 1)))
        self.terminal_s = float(terminal_s)
        self.max_duration_s = float(max_duration_s)
        self.min_duration_s = float(self.problem.phases[0].min_duration or 0.0)
        self.records: list[SlewRecord] = []
        self.optimum_figures: dict | None = None
        self._plan: SlewPlan | None = None
        self._engaged = False             # a plan from a measured state exists (not just the pre-flight one)
        self._next_id = 1
        self._last_attitude: np.ndarray | None = None

    @property
    def current_plan(self) -> SlewPlan | None:
        return self._plan

    # -- planning ---------------------------------------------------------------------------------------
    def initialize(self, state: MeasuredState | None = None) -> PlanSnapshot:
        """Pre-flight: the free-t0 optimum (Yan's benchmark) from rest, the first plan and warm start."""
        started = time.perf_counter()
        solution = self.preflight_solver.solve()
        if not solution.success:
            raise RuntimeError(f"pre-flight slew optimum failed: {solution.summary()}")
        phase = solution.phases[0]
        self.optimum_figures = {"slew_time_s": float(phase.tf - phase.t0), "start_s": float(phase.t0),
                                "iterations": solution.iterations, "solve_time_s": solution.solve_time_s}
        self._plan = self._make_plan(solution, CommandStatus.OK, "", 0)
        self._record(float(solution.phases[0].t0), CommandStatus.OK, solution, started)
        return self._plan.snapshot

    def replan_wanted(self, t: float) -> bool:
        return self._plan is None or not self._engaged or self._plan.cutoff_time - t > self.terminal_s

    def replan(self, state: MeasuredState, wall_budget_s: float | None = None) -> PlanSnapshot:
        from ps_guidance.realtime.horizon import shifted_guess
        from ps_guidance.solve import Guess

        started = time.perf_counter()
        t = float(state.time)
        x = _extras(state, self.STATE_KEYS)
        # The dynamics keep |q| and the target has |q| = 1: a measured norm off by 1e-7 makes the window
        # infeasible (measured: IPOPT "Infeasible_Problem_Detected" from a plan's own interpolated state).
        x[3:7] /= np.linalg.norm(x[3:7])
        solver, mesh = self.solver, self.mesh
        solver.fix_initial_state("slew", dict(zip(self.slew.STATE_NAMES, map(float, x))))
        solver.set_time("slew", t0=t, tf=(t + self.min_duration_s, t + self.max_duration_s))
        good = self._plan.solution
        if self._engaged:
            guess = shifted_guess(good, mesh, {"slew": (t, max(float(good.phases[0].tf), t + self.min_duration_s))})
        else:                                   # the pre-flight optimum moved to the actual start
            guess = Guess.translated(good, mesh, float(t) - float(good.phases[0].t0))
        remaining = None if wall_budget_s is None else max(wall_budget_s - (time.perf_counter() - started), 1e-3)
        solution = solver.solve(guess, warm=True, max_wall_time=remaining, costates=False)
        if solution.success:
            self._plan = self._make_plan(solution, CommandStatus.OK, "", state.sequence)
            self._engaged = True
            self._record(t, CommandStatus.OK, solution, started)
            return self._plan.snapshot
        reason = f"re-solve {solution.status.value} ({solution.return_status}): flying plan {self._plan.plan_id}"
        self._plan = replace(self._plan, status=CommandStatus.FALLBACK_PREVIOUS_PLAN, reason=reason)
        self._record(t, CommandStatus.FALLBACK_PREVIOUS_PLAN, solution, started, deadline=
                     solution.status.value == "TIME_LIMIT")
        return replace(self._plan.snapshot, status=CommandStatus.FALLBACK_PREVIOUS_PLAN)

    # -- commands -----------------------------------------------------------------------------------------
    def attitude_body_to_inertial(self, t: float, q_orbit: np.ndarray) -> np.ndarray:
        """Hamilton (x, y, z, w) body -> inertial of Yan's q (body w.r.t. the orbit frame) at orbit time t."""
        from ps_guidance.problems.yan import magnetic

        s = self.slew
        r_oe = np.array(magnetic.inertial_to_orbit(s.ORBIT_RATE * t, s.INCLINATION, s.RAAN))
        r_bo = np.array(magnetic.orbit_to_body(*(q_orbit / np.linalg.norm(q_orbit))))
        return quaternion_from_matrix(r_oe.T @ r_bo.T)

    def command_at(self, t: float) -> Command:
        plan = self._plan
        if plan is None:
            return Command(time=float(t), status=CommandStatus.WAITING, thrust=0.0,
                           thrust_direction=np.array([1.0, 0.0, 0.0]), attitude=IDENTITY_QUATERNION,
                           reason="no plan yet", controls={k: 0.0 for k in DIPOLE_KEYS})
        phase = plan.solution.phases[0]
        tf = plan.cutoff_time
        t_eval = min(max(float(t), float(phase.t0)), tf)
        values = phase.interpolate(np.array([t_eval]))
        # Controls: piecewise linear between the nodes. The degree-31 interpolant of a bang-bang control
        # rings between nodes (measured: the closed loop then drifts to a 270-s slew, 1.1 deg short).
        dipoles = np.clip([float(np.interp(t_eval, phase.time, phase.controls[n])) for n in self.slew.CONTROL_NAMES],
                          -self.slew.MAX_DIPOLE, self.slew.MAX_DIPOLE)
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

    def _record(self, t, status, solution, started, deadline=False) -> None:
        self.records.append(SlewRecord(float(t), CommandStatus(status), solution.status.value, solution.iterations,
                                       solution.solve_time_s, time.perf_counter() - started,
                                       float(solution.phases[0].tf), True, bool(deadline)))


class SlewLaw:
    """The slew engine as a guidance law: the command at the state's time from the current plan."""

    def __init__(self, engine: SlewEngine):
        self.engine = engine

    def command(self, state: MeasuredState) -> Command:
        return replace(self.engine.command_at(state.time), state_sequence=state.sequence,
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
