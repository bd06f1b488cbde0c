"""guidance_node: the ROS 2 adapter around a guidance law or the pseudospectral engine.

Subscribes ``/vehicle/state`` (ps_guidance_msgs/VehicleState); answers every state with a
``/guidance/command`` (ps_guidance_msgs/GuidanceCommand) and republishes the current command at
``command_rate_hz`` on a steady-clock timer, so it never goes silent: with no state yet the status is
WAITING, with a state older than ``stale_after_s`` STALE_STATE, after a rejected state INVALID_STATE.
Thrust and attitude are mirrored on ``/guidance/thrust`` (geometry_msgs/Vector3Stamped, N, inertial) and
``/guidance/attitude`` (geometry_msgs/QuaternionStamped) for generic tools.

``law:=pseudospectral`` runs :class:`ps_guidance.realtime.engine.GuidanceEngine` on the flight case
``case`` (its guidance NLP, mesh and engine settings, e.g. ``ours-IV``):

* at start-up a pre-flight (cold) solve from the nominal launch state; the node says "guidance_node up"
  only when it has a plan to fly;
* a **worker thread** re-solves (warm) from the latest accepted state once per ``guidance_period_s`` of
  mission time, within ``solve_budget_s`` of wall time, and publishes ``/guidance/plan``
  (ps_guidance_msgs/GuidancePlan) and ``/diagnostics`` after every attempt; commands are interpolated from
  the current plan (``engine.command_at``), so state intake and command output never wait for a solve;
* with ``lockstep:=true`` (deterministic runs against a lockstep simulator) the answer to a state that
  triggers a re-solve is sent when that re-solve is done, so results do not depend on machine speed.

``law:=pendulum`` flies Yan's inverted pendulum on a cart the same way (worker thread, lockstep answers):
:class:`ps_guidance.realtime.receding.RecedingHorizonEngine` on the 10-s, 32-point window from a pre-flight
plan at the nominal 15° start, re-solved every 0.5 s of mission time, and at every state the inner-loop LTV
tracking correction (``pendulum_inner_loop``); commands carry ``cart_force[N]``, states must carry the
extras ``x[m]``, ``v[m/s]``, ``theta[rad]``, ``omega[rad/s]``.

``law:=npsat1_slew`` flies Yan's NPSAT1 time-optimal magnetic slew (:class:`ps_guidance.ros.yan_laws.SlewEngine`):
a pre-flight free-t0 optimum, a re-plan from the first measured state, then warm shrinking-horizon re-plans
every ``guidance_period_s`` (10 s) in the worker (lockstep answers), none in the last ``slew_terminal_s``;
commands carry ``dipole_x/y/z[A*m^2]``, the planned attitude (body -> inertial) and ``cutoff_time`` = the
planned end of the slew; states must carry the extras ``w1..w3[rad/s]``, ``q1..q4[-]`` (body w.r.t. the orbit
frame). ``law:=magnetic`` runs Yan's pseudospectral LQ law (:class:`ps_guidance.ros.yan_laws.MagneticLaw`) in
the state callback (about 20 ms): a one-orbit gain every ``guidance_period_s`` (50 s), the dipole held between
updates; states carry ``phi/theta/psi[rad]``, ``w1..w3[rad/s]``. ``pendulum_ekf`` filters the pendulum's states
with the offline EKF before guidance sees them; ``pendulum_outer/inner_delay_s`` and
``pendulum_delay_compensation`` fly the Eq. 2.104 delay study.

Callbacks run on one executor thread (rclpy's multi-threaded executor was measured 100x slower here);
solves run in the worker. All numerics are in :mod:`ps_guidance.realtime`; this file only adapts.
"""
from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import replace

from ps_guidance.ros.dds_guard import require_loopback
from ps_guidance.ros.processes import end_with_parent
from ps_guidance.realtime.types import CommandStatus
from ps_guidance.ros.parameters import ParameterSpec

FLIGHT_CASES = ("ours-IV", "ours-III", "ours-IV-coast", "ours-III-coast", "rea-IV", "rea-III", "rea-II", "rea-I")

GUIDANCE_PARAMETERS = (
    ParameterSpec("law", str, "vertical_ascent", "guidance law / engine to run",
                  choices=("vertical_ascent", "pseudospectral", "pendulum", "npsat1_slew", "magnetic")),
    ParameterSpec("frame_id", str, "eci", "inertial frame id expected on states and stamped on commands"),
    ParameterSpec("command_rate_hz", float, 10.0, "rate of the steady command heartbeat", "Hz", 0.5, 1000.0),
    ParameterSpec("stale_after_s", float, 1.0, "state age (wall clock) after which commands say STALE_STATE",
                  "s", 0.01, 3600.0, live=True),
    ParameterSpec("max_thrust_n", float, 15_000.0, "vertical_ascent: thrust while propellant remains", "N", 0.0),
    ParameterSpec("dry_mass_kg", float, 200.0, "vertical_ascent: mass below which propellant is exhausted",
                  "kg", 0.0),
    ParameterSpec("case", str, "ours-IV", "pseudospectral: flight case whose guidance NLP, mesh and engine "
                  "settings to use (ps-guidance fly CASE)", choices=FLIGHT_CASES),
    ParameterSpec("guidance_period_s", float, 0.0, "mission time between re-solves / gain updates (0 = the "
                  "law's default: the case's cycle; pendulum 0.5 s; npsat1_slew 10 s; magnetic 50 s)", "s", 0.0,
                  1000.0),
    ParameterSpec("solve_budget_s", float, 0.0, "pseudospectral/pendulum/npsat1_slew: wall-time budget per "
                  "re-solve (0 = the case's budget; pendulum 0.5 s; npsat1_slew 10 s)", "s", 0.0, 600.0, live=True),
    ParameterSpec("derivatives", str, "case", "pseudospectral: how the guidance NLPs evaluate their derivatives: "
                  "compiled C (same iterates, ~2x less CPU per IPOPT iteration on ours-IV-coast; cached in "
                  "$PS_GUIDANCE_CACHE or ~/.cache/ps_guidance, the first start compiles for ~2 min), CasADi's "
                  "virtual machine, or as the case says (ours-*-coast compiled)",
                  choices=("case", "compiled", "virtual-machine")),
    ParameterSpec("lockstep", bool, False, "pseudospectral/pendulum/npsat1_slew: answer a state that triggers a "
                  "re-solve only after that re-solve (deterministic runs with a lockstep simulator)"),
    ParameterSpec("pendulum_points", int, 32, "pendulum: LGL points of the receding window", "", 8, 128),
    ParameterSpec("pendulum_horizon_s", float, 10.0, "pendulum: receding window length", "s", 1.0, 100.0),
    ParameterSpec("pendulum_inner_loop", bool, True, "pendulum: LTV tracking QP of the outer plan at every "
                  "state (Yan's inner loop, Eq. 2.85 bound on the total force)"),
    ParameterSpec("pendulum_ekf", bool, False, "pendulum: filter the measured states with the EKF of the offline "
                  "study (Eq. 2.100 process / Eq. 2.101 measurement noise model) before guidance uses them"),
    ParameterSpec("pendulum_outer_delay_s", float, 0.0, "pendulum: a re-plan becomes available this long after "
                  "its measurement (Yan Eq. 2.104: 0.12 s)", "s", 0.0, 1.0),
    ParameterSpec("pendulum_inner_delay_s", float, 0.0, "pendulum: the cart gets a command this long after the "
                  "state it answers (Eq. 2.104: 0.012 s; the simulator's actuation_delay_s)", "s", 0.0, 1.0),
    ParameterSpec("pendulum_delay_compensation", bool, True, "pendulum: with delays, plan from the state "
                  "predicted across them (Yan Fig. 2.2) instead of flying the late result"),
    ParameterSpec("slew_points", int, 32, "npsat1_slew: LGL points of the shrinking-horizon slew NLP, a multiple of 8 (4 segments x N/4)", "", 8, 64),
    ParameterSpec("slew_terminal_s", float, 40.0, "npsat1_slew: stop re-planning when the plan ends within this "
                  "and fly it to its end (the NLP's minimum duration is 30 s)", "s", 30.0, 600.0),
    ParameterSpec("magnetic_case", int, 1, "magnetic: inertia case of the guidance model (1: 5, 5.1, 2; "
                  "2: 5.1, 2, 5 kg m^2)", "", 1, 2),
    ParameterSpec("magnetic_eccentricity", float, 0.1, "magnetic: orbit eccentricity of the guidance model "
                  "(perigee altitude 560 km)", "", 0.0, 0.5),
    ParameterSpec("magnetic_points", int, 30, "magnetic: LGL points of the one-orbit PS law", "", 8, 80),
)

PENDULUM_NOMINAL_ANGLE_DEG = 15.0     # Yan Eq. 2.98: the guidance's pre-flight knowledge of the start


class EngineLaw:
    """The engine seen as a guidance law: the command at the state's time from the current plan (no ROS).

    ``hold_midpoint``: the simulator holds each command until the next state (zero-order hold over the state
    spacing, measured here from consecutive states). A powered command is therefore sampled at the middle of
    the interval it will be held over (ended early by a scheduled engine-off or cut-off inside it), so that
    the impulse flown agrees with the plan's interpolant to second order in the spacing. Sampled at the
    interval's start instead, thrust that ramps by ~40 kN/s in the final burn is flown 2 kN off on average,
    which the engine's thrust estimate then reads as a thrust error (docs/realtime.md, "Estimator over DDS")."""

    MAX_HOLD_S = 1.0        # a longer gap between states is a dropped state, not the actuator's hold

    def __init__(self, engine, hold_midpoint: bool = True):
        self.engine = engine
        self.hold_midpoint = hold_midpoint
        self._last_state_time: float | None = None
        self._hold_s: float | None = None

    def command(self, state):
        t = float(state.time)
        if self._last_state_time is not None and t != self._last_state_time:   # the same state twice (lockstep
            spacing = t - self._last_state_time                                # answer after a re-plan): same hold
            self._hold_s = spacing if 0.0 < spacing <= self.MAX_HOLD_S else None
        self._last_state_time = t
        hold = self._hold_s
        self.engine.refresh_cutoff(state)    # terminal phase: the cutoff from this state, not a period-old one
        command = self.command_for(state, t)
        if not self.hold_midpoint or hold is None or command.thrust <= 0.0 or command.status in (
                CommandStatus.WAITING, CommandStatus.CUTOFF, CommandStatus.COAST):
            return command
        end = t + hold
        for limit in (command.engine_off_time, command.cutoff_time):
            if math.isfinite(limit) and t < limit < end:
                end = limit
        middle = self.command_for(state, 0.5 * (t + end))
        if middle.status != command.status or middle.thrust <= 0.0:
            return command          # a plan or status change inside the hold: the start sample is the honest one
        return replace(middle, time=command.time, plan_age=command.plan_age, cutoff_time=command.cutoff_time,
                       engine_off_time=command.engine_off_time)

    def command_for(self, state, t: float):
        """The command the plan gives for mission time ``t`` (the state's time, or later under a delay)."""
        command = self.engine.command_at(t)
        plan = self.engine.current_plan
        plan_age = 0.0 if plan is None else t - float(plan.snapshot.times[0])
        cutoff = getattr(plan, "cutoff_time", None) if plan is not None else None
        # the next coast of a powered command: the simulator turns the engine off there, between commands
        coasts = getattr(plan, "coasts", ()) if plan is not None and command.thrust > 0.0 else ()
        engine_off = min((c.start for c in coasts if c.start > t), default=float("nan"))
        return replace(command, state_sequence=state.sequence, phase_index=state.phase_index, plan_age=plan_age,
                       cutoff_time=float("nan") if cutoff is None else float(cutoff),
                       engine_off_time=float(engine_off))


class PendulumLaw(EngineLaw):
    """Yan's pendulum guidance as a law: the outer receding-horizon plan (``engine.command_at``) plus, if
    ``inner`` (an :class:`~ps_guidance.realtime.ltv_tracking.LtvTrackingQP`), the inner-loop correction
    δU at the state from the LTV tracking QP over the rest of the flown window, total force clipped to the
    bounds (Eq. 2.85) -- the inner step of :mod:`ps_guidance.yan.pendulum_flight`, once per state. A failed
    QP, or less than 1 s of window left, flies the outer force alone (no ROS).

    ``inner_delay_s`` (Eq. 2.104 δτ2): the command reaches the cart that long after the state. With
    ``compensate`` the state is predicted across it with the force still acting (the previous command) and
    the command is computed for t + δτ2 (Yan Fig. 2.2); without, it is computed for t and flown late."""

    def __init__(self, engine, inner=None, inner_delay_s: float = 0.0, compensate: bool = True):
        super().__init__(engine)
        self.inner = inner
        self.inner_delay_s = float(inner_delay_s)
        self.compensate = compensate
        self.last_force = 0.0
        self.inner_solves = self.inner_failures = 0

    def command(self, state):
        import numpy as np

        adapter = self.engine.problem
        t, x = float(state.time), adapter.vector_from_measurement(state)
        if self.compensate and self.inner_delay_s > 0.0:
            steps = max(1, int(math.ceil(self.inner_delay_s / 0.002)))
            h = self.inner_delay_s / steps
            u = np.array([self.last_force])
            for _ in range(steps):                       # RK4 with the force acting until the new one lands
                k1 = adapter.derivative(t, x, u)
                k2 = adapter.derivative(t, x + 0.5 * h * k1, u)
                k3 = adapter.derivative(t, x + 0.5 * h * k2, u)
                k4 = adapter.derivative(t, x + h * k3, u)
                x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
                t += h
        command = self._inner_command(state, t, x)
        force = command.controls.get(adapter.keyed_control_names()[0])
        if force is not None and command.status != CommandStatus.WAITING:
            self.last_force = float(force)
        return command

    def _inner_command(self, state, t: float, x):
        import numpy as np

        command = self.command_for(state, t)
        adapter = self.engine.problem
        plan = self.engine.flown_plan(t)
        if self.inner is None or plan is None:
            return command
        t_end = plan.t_end
        if t_end - t < 1.0:
            return command
        node_t = self.inner.node_times(t, t_end)
        values = plan.solution.phases[0].interpolate(node_t - plan.time_offset)
        x_ref = np.column_stack([values[n] for n in adapter.state_names])
        u_ref = np.clip(np.column_stack([values[n] for n in adapter.control_names]),
                        adapter.control_lower, adapter.control_upper)
        result = self.inner.solve(t, t_end, x_ref, u_ref, x - x_ref[0])
        self.inner_solves += 1
        if not result.success:
            self.inner_failures += 1
            return command
        outer = np.array([command.controls[k] for k in adapter.keyed_control_names()])
        total = np.clip(outer + result.delta_control_at(t), adapter.control_lower, adapter.control_upper)
        return replace(command, controls={k: float(v) for k, v in zip(adapter.keyed_control_names(), total)})


def build_pendulum_law(points: int, horizon_s: float, inner_loop: bool, outer_delay_s: float = 0.0,
                       inner_delay_s: float = 0.0, compensate: bool = True):
    """Receding-horizon engine, law and nominal start state of Yan's pendulum (Q = I, R = 1), with the
    Eq. 2.104 delays (outer: the plan is available ``outer_delay_s`` after its measurement; inner: the
    command acts ``inner_delay_s`` after its state) compensated by prediction or not."""
    import numpy as np

    from ps_guidance.problems.yan import pendulum
    from ps_guidance.realtime.pendulum_guidance import PendulumGuidanceProblem
    from ps_guidance.realtime.receding import RecedingConfig, RecedingHorizonEngine

    adapter = PendulumGuidanceProblem(points, horizon_s)
    engine = RecedingHorizonEngine(adapter, RecedingConfig(delay_s=outer_delay_s, compensate=compensate))
    inner = None
    if inner_loop:
        from ps_guidance.realtime.ltv_tracking import LtvTrackingQP

        q = np.diag(pendulum.Q_DIAGONAL)            # inner weights: the outer Q and R, as offline
        inner = LtvTrackingQP(pendulum.casadi_dynamics(), points, q, [[pendulum.R_WEIGHT]], 10.0 * np.eye(4),
                              [-pendulum.MAX_FORCE], [pendulum.MAX_FORCE], solver="daqp")
    nominal = adapter.measurement(0.0, np.array([0.0, 0.0, math.radians(PENDULUM_NOMINAL_ANGLE_DEG), 0.0]))
    return engine, PendulumLaw(engine, inner, inner_delay_s, compensate), nominal


def build_pseudospectral_engine(case_name: str, derivatives: str = "case"):
    """Engine and nominal launch state of a flight case (the guidance's pre-flight knowledge), its NLPs'
    derivatives as ``derivatives`` says (``flight.cases.DERIVATIVES``)."""
    from ps_guidance.flight.cases import case_named, with_derivatives
    from ps_guidance.flight.simulator import build_engine
    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE, launch_initial_state
    from ps_guidance.realtime.types import MeasuredState

    case = case_named(case_name)
    case = with_derivatives(case, derivatives)
    mission = REA_SINGLE_STAGE_GUIDANCE
    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)
    nominal = MeasuredState(time=0.0, position=start.position, velocity=start.velocity,
                            mass=mission.vehicle.initial_mass)
    return case, build_engine(case, mission), nominal


def main(args: list[str] | None = None) -> int:
    end_with_parent()
    require_loopback()
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.clock import Clock, ClockType
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from ps_guidance_msgs.msg import GuidanceCommand, GuidancePlan, VehicleState

    from ps_guidance.realtime.session import GuidanceSession
    from ps_guidance.realtime.types import CommandStatus
    from ps_guidance.realtime.vertical_ascent import VerticalAscentLaw
    from ps_guidance.ros import parameters
    from ps_guidance.ros.conversions import command_to_msg, msg_to_state, plan_to_msg, seconds_to_time

    class GuidanceNode(Node):
        def __init__(self):
            super().__init__("guidance_node")
            # -- parameters ---------------------------------------------------
            self.params = parameters.declare(self, GUIDANCE_PARAMETERS)
            self.add_on_set_parameters_callback(self._on_set_parameters)
            self.lock = threading.Lock()
            self.answered_sequence = 0          # last state a command has answered
            self.pending_state = None           # state waiting for the worker (lockstep answers)
            self.engine = None
            self.estimator = None               # pendulum EKF on the measured states (pendulum_ekf)
            # -- guidance law -------------------------------------------------
            if self.params["law"] == "pseudospectral":
                case, self.engine, nominal = build_pseudospectral_engine(self.params["case"],
                                                                       self.params["derivatives"])
                self.period = self.params["guidance_period_s"] or case.cycle_s
                self.budget = self.params["solve_budget_s"] or case.wall_budget_s
                self.get_logger().info(f"pre-flight solve for case {case.name} (derivatives: "
                                       f"{self.engine.problem.derivatives}) ...")
                snapshot = self.engine.initialize(nominal)      # raises: no plan, nothing to fly
                self.get_logger().info(f"pre-flight plan: {snapshot.solver_status}, {snapshot.iterations} it, "
                                       f"{snapshot.solve_time:.2f} s, objective {snapshot.objective:.6f}")
                law = EngineLaw(self.engine)
                self.next_replan = self.period
            elif self.params["law"] == "pendulum":
                self.engine, law, nominal = build_pendulum_law(self.params["pendulum_points"],
                                                               self.params["pendulum_horizon_s"],
                                                               self.params["pendulum_inner_loop"],
                                                               self.params["pendulum_outer_delay_s"],
                                                               self.params["pendulum_inner_delay_s"],
                                                               self.params["pendulum_delay_compensation"])
                if self.params["pendulum_ekf"]:
                    from ps_guidance.ros.yan_laws import PendulumEstimator

                    self.estimator = PendulumEstimator(self.engine.problem.keyed_state_names())
                self.period = self.params["guidance_period_s"] or 0.5
                self.budget = self.params["solve_budget_s"] or 0.5
                self.get_logger().info(f"pre-flight solve for Yan's pendulum ({self.params['pendulum_points']} "
                                       f"points, {self.params['pendulum_horizon_s']} s window) ...")
                snapshot = self.engine.initialize(nominal)
                self.get_logger().info(f"pre-flight plan: {snapshot.solver_status}, {snapshot.iterations} it, "
                                       f"{snapshot.solve_time:.3f} s, objective {snapshot.objective:.6f}")
                self.next_replan = self.period
            elif self.params["law"] == "npsat1_slew":
                from ps_guidance.ros.yan_laws import SlewEngine, SlewLaw

                self.engine = SlewEngine(self.params["slew_points"], self.params["slew_terminal_s"])
                # 10 s: the plan's dipoles switch ~9 times in 231 s (each axis stays >= ~45 s on a bound), so
                # every arc is corrected >= 4 times, while a warm re-solve on the 4 x 8 real-time NLP takes
                # 0.1-1.8 s (median 0.14 s, so it fits the period in real time too). Measured over DDS in
                # lockstep: 235.2 s slew, 0.13 deg short at the end (the old 32-point NLP: 247 s, 0.57 deg).
                self.period = self.params["guidance_period_s"] or 10.0
                self.budget = self.params["solve_budget_s"] or 10.0
                self.get_logger().info(f"pre-flight: NPSAT1 free-t0 slew optimum ({self.params['slew_points']} "
                                       "points) ...")
                snapshot = self.engine.initialize()
                self.get_logger().info(f"pre-flight plan: {snapshot.solver_status}, {snapshot.iterations} it, "
                                       f"{snapshot.solve_time:.2f} s, slew {snapshot.objective:.2f} s from "
                                       f"{snapshot.times[0]:.2f} s")
                law = SlewLaw(self.engine)
                self.next_replan = -math.inf        # the first state re-plans from the measured start
            elif self.params["law"] == "magnetic":
                from ps_guidance.ros.yan_laws import MagneticLaw

                law = MagneticLaw(self.params["magnetic_case"], self.params["magnetic_eccentricity"],
                                  self.params["magnetic_points"], self.params["guidance_period_s"] or 50.0)
                warm_up_s = law.warm_up()
                self.get_logger().info(f"magnetic PS law: case {self.params['magnetic_case']}, e = "
                                       f"{self.params['magnetic_eccentricity']}, {self.params['magnetic_points']} "
                                       f"points, update every {law.period_s:.0f} s over one orbit (first "
                                       f"evaluation {warm_up_s * 1e3:.0f} ms)")
            else:
                law = VerticalAscentLaw(self.params["max_thrust_n"], self.params["dry_mass_kg"])
            self.session = GuidanceSession(law, frame_id=self.params["frame_id"],
                                           stale_after_s=self.params["stale_after_s"])
            # -- publishers ---------------------------------------------------
            self.command_pub = self.create_publisher(GuidanceCommand, "/guidance/command", 10)
            self.thrust_pub = self.create_publisher(Vector3Stamped, "/guidance/thrust", 10)
            self.attitude_pub = self.create_publisher(QuaternionStamped, "/guidance/attitude", 10)
            self.plan_pub = self.create_publisher(GuidancePlan, "/guidance/plan", 10)
            self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            # -- subscriptions and timer --------------------------------------
            self.state_sub = self.create_subscription(VehicleState, "/vehicle/state", self._on_state, 50)
            self.steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.timer = self.create_timer(1.0 / self.params["command_rate_hz"], self._on_tick, clock=self.steady)
            # -- solver worker --------------------------------------------------
            self.replan_request = threading.Event()
            self.stopping = threading.Event()
            self.replans = self.deadline_misses = 0
            if self.engine is not None:
                self.publish_plan(self.engine.current_plan.snapshot, "pre-flight")
                self.worker = threading.Thread(target=self._solve_loop, name="guidance-solver", daemon=True)
                self.worker.start()
            self.get_logger().info(f"guidance_node up: law={self.params['law']} "
                                   f"command_rate={self.params['command_rate_hz']} Hz")

        # -- parameters -------------------------------------------------------------
        def _on_set_parameters(self, changes: list[Parameter]) -> SetParametersResult:
            by_name = {s.name: s for s in GUIDANCE_PARAMETERS}
            for change in changes:
                spec = by_name.get(change.name)
                if spec is None:
                    continue  # ROS's own (use_sim_time, ...)
                if not spec.live:
                    return SetParametersResult(successful=False, reason=f"{change.name} is read-only at run time")
                reason = spec.check(change.value)
                if reason:
                    return SetParametersResult(successful=False, reason=reason)
            for change in changes:
                if change.name == "stale_after_s":
                    with self.lock:
                        self.session.stale_after_s = float(change.value)
                elif change.name == "solve_budget_s" and self.engine is not None:
                    self.budget = float(change.value) or self.budget
            return SetParametersResult(successful=True)

        # -- output ------------------------------------------------------------------
        def _publish(self, command, stamp):
            frame = self.params["frame_id"]
            self.command_pub.publish(command_to_msg(command, stamp, frame))
            thrust = Vector3Stamped()
            thrust.header.stamp, thrust.header.frame_id = stamp, frame
            thrust.vector.x, thrust.vector.y, thrust.vector.z = (float(v) for v in command.thrust_vector)
            self.thrust_pub.publish(thrust)
            attitude = QuaternionStamped()
            attitude.header.stamp, attitude.header.frame_id = stamp, frame
            (attitude.quaternion.x, attitude.quaternion.y, attitude.quaternion.z,
             attitude.quaternion.w) = (float(v) for v in command.attitude)
            self.attitude_pub.publish(attitude)

        def publish_plan(self, snapshot, note: str = ""):
            stamp = self.get_clock().now().to_msg()
            record = self.engine.records[-1] if self.engine.records else None
            plan_msg = plan_to_msg(snapshot, stamp, self.params["frame_id"])
            if record is not None and getattr(record, "solved", False) and snapshot.status not in (CommandStatus.OK,
                                                                                CommandStatus.INFEASIBLE_RELAXED):
                # the trajectory is the plan still in force; the statistics are those of the failed attempt
                plan_msg.solver_status = record.solver_status
                plan_msg.iterations = int(record.iterations)
                plan_msg.solve_time = float(record.solve_time_s)
            self.plan_pub.publish(plan_msg)
            array = DiagnosticArray()
            array.header.stamp = stamp
            status = DiagnosticStatus(name="guidance_node: pseudospectral engine", hardware_id="ps_guidance")
            ok = snapshot.status in (CommandStatus.OK, CommandStatus.INFEASIBLE_RELAXED)
            status.level = DiagnosticStatus.OK if ok else DiagnosticStatus.WARN
            status.message = f"{snapshot.status.name} {note}".strip()
            values = {"plan_id": snapshot.plan_id, "solver_status": plan_msg.solver_status,
                      "iterations": plan_msg.iterations, "solve_time_s": f"{plan_msg.solve_time:.4f}",
                      "objective": f"{snapshot.objective:.8g}", "replans": self.replans,
                      "deadline_misses": self.deadline_misses,
                      "rejected_states": sum(self.session.rejected.values()) if hasattr(self, "session") else 0}
            if record is not None:
                values["replan_wall_time_s"] = f"{record.wall_time_s:.4f}"
            if getattr(getattr(self.engine, "config", None), "estimate_air_density", False):   # air-data estimate
                values["air_density_scale"] = f"{self.engine.problem.air_density_scale:.5f}"
                values["air_q_factor"] = f"{self.engine.problem.air_q_factor:.5f}"
                values["air_data_samples"] = self.engine.air_estimator.samples
            if getattr(getattr(self.engine, "config", None), "estimate_thrust_scale", False):
                # what the predictions (and the burn-coast-burn NLPs) fly: delivered / commanded thrust
                values["thrust_scale"] = f"{self.engine.problem.thrust_model_scale:.5f}"
                planned = getattr(self.engine.problem, "planned_thrust_scale", None)
                if planned is not None:                 # the coast NLPs: slewed toward the estimate
                    values["planned_thrust_scale"] = f"{planned:.5f}"
            axial = getattr(self.engine, "axial_estimator", None)
            if axial is not None:                       # the axial-force estimate (δC_A at a few Mach numbers)
                values["axial_samples"] = axial.samples
                values["axial_thrust_scale"] = f"{axial.thrust_scale:.5f}"
                for mach in (0.8, 1.2, 2.0, 4.0):
                    values[f"axial_dCA_M{mach:g}"] = f"{axial.axial_correction(mach):+.4f}"
                # above it the guidance flies the value at it (AxialForceEstimator.planning_corrections)
                values["axial_frontier_mach"] = ("none" if axial.frontier_mach is None
                                                 else f"{axial.frontier_mach:.3f}")
            status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
            array.status = [status]
            self.diagnostics_pub.publish(array)

        # -- input -------------------------------------------------------------------
        def _on_state(self, msg: VehicleState):
            try:
                state = msg_to_state(msg)
            except ValueError as exc:
                self.get_logger().warning(f"malformed state: {exc}", throttle_duration_sec=1.0)
                return
            defer = False
            with self.lock:
                if self.estimator is not None:
                    state = self.estimator.filter(state)
                command = self.session.on_state(state, time.monotonic())
                accepted = self.session.last_state is state
                if self.engine is not None and accepted and state.time >= self.next_replan \
                        and not self.session.finished and self._replan_wanted(state.time):
                    self.next_replan = state.time + self.period
                    defer = self.params["lockstep"]
                    self.pending_state = state if defer else None
                    self.latest_for_worker = state
                    self.replan_request.set()
                if not defer:
                    self.answered_sequence = state.sequence
                    if accepted:
                        self._note_answer(state, command)
            if command.status == CommandStatus.INVALID_STATE:
                self.get_logger().warning(f"{command.reason} (rejected so far: {dict(self.session.rejected)})",
                                          throttle_duration_sec=1.0)
            if not defer:
                self._publish(command, msg.header.stamp)

        def _on_tick(self):
            with self.lock:
                command = self.session.on_tick(time.monotonic())
                if self.pending_state is not None and command.status == CommandStatus.STALE_STATE:
                    # waiting for our own re-solve in lockstep: the state is not stale, we are computing
                    command = replace(command, status=self.session.last_command.status,
                                      reason="re-solve in progress")
                command = replace(command, state_sequence=self.answered_sequence)
            self._publish(command, self.get_clock().now().to_msg())

        def _replan_wanted(self, t: float) -> bool:
            wanted = getattr(self.engine, "replan_wanted", None)    # the slew's terminal phase says no
            return True if wanted is None else bool(wanted(t))

        def _note_answer(self, state, command):
            """The EKF predicts with the force the cart really gets: this answer, after the actuation delay."""
            import numpy as np

            if self.estimator is None or command.status in (CommandStatus.WAITING, CommandStatus.INVALID_STATE):
                return
            force = command.controls.get("cart_force[N]")
            if force is not None:
                adapter = self.engine.problem          # the cart clips to the same bounds (Eq. 2.85)
                self.estimator.note_force(state.time + self.params["pendulum_inner_delay_s"],
                                          float(np.clip(force, adapter.control_lower[0], adapter.control_upper[0])))

        # -- worker ------------------------------------------------------------------
        def _solve_loop(self):
            while not self.stopping.is_set():
                if not self.replan_request.wait(timeout=0.2):
                    continue
                self.replan_request.clear()
                with self.lock:
                    state = self.latest_for_worker
                try:
                    snapshot = self.engine.replan(state, self.budget)
                except Exception as exc:  # noqa: BLE001 - the node must keep flying and say why
                    self.get_logger().error(f"re-solve raised {type(exc).__name__}: {exc}")
                    snapshot = None
                self.replans += 1
                record = self.engine.records[-1] if self.engine.records else None
                if record is not None and getattr(record, "deadline_missed", False):
                    self.deadline_misses += 1
                if snapshot is not None:
                    self.publish_plan(snapshot, f"after state {state.sequence}")
                with self.lock:
                    pending, self.pending_state = self.pending_state, None
                    if pending is not None:
                        command = self.session.law.command(pending)
                        if snapshot is not None and snapshot.status not in (CommandStatus.OK,):
                            if command.status == CommandStatus.OK:
                                command = replace(command, status=snapshot.status,
                                                  reason=command.reason or "see /guidance/plan")
                        self.session.last_command = command
                        self.session.finished = self.session.finished or command.status == CommandStatus.CUTOFF
                        self.answered_sequence = pending.sequence
                        self._note_answer(pending, command)
                if pending is not None:
                    self._publish(command, seconds_to_time(pending.time))

    rclpy.init(args=args if args is not None else sys.argv)
    try:
        node = GuidanceNode()
    except parameters.ParameterError as exc:
        print(f"guidance_node: {exc}", file=sys.stderr)
        rclpy.shutdown()
        return 2
    # rclpy's MultiThreadedExecutor costs tens to hundreds of ms per callback
    # here (measured: state->command p90 0.53 s against ~4 ms single-threaded),
    # so callbacks stay short on one executor thread and solves run in the worker.
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.stopping.set()
        executor.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
