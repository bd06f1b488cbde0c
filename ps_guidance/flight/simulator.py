"""Fly a :class:`~.cases.FlightCase`: truth dynamics, navigation, guidance cycle, commands between nodes.

* Truth: :func:`ps_guidance.models.truth_dynamics` (eq. 8.2; exact US 1976, simplified or bilinear tabular
  aerodynamics, dispersions), integrated with classical RK4 at ``case.step_s`` (0.05 s: ~20 000 steps per
  flight; tests/flight checks it against scipy's adaptive DOP853). Guidance periods are multiples of the
  step, so command jumps at re-plans fall on step boundaries.
* Commands are *interpolated*: ``engine.command_at`` is evaluated at every RK stage, as the thesis'
  ode45 evaluated its splines (Rea §8.1); q and the sensed acceleration are recorded at every step, i.e.
  between LGL nodes and between guidance cycles, over the whole flight.
* The engine's CUTOFF is located to 1e-6 s by bisection and the flight ends there (or at propellant
  depletion / ``max_time_s``).
* Latency: a plan computed from the state measured at t_k is flown from t_k + latency (the engine's delay
  compensation); in this offline run the simulated clock does not wait for the solver, the measured wall
  time of each solve is recorded and compared with the budget instead.
"""
from __future__ import annotations

import math
import sys
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE, SimplifiedAerodynamics, STANDARD_GRAVITY,
                                TabularAerodynamics, UsStandardAtmosphere1976, gravity_acceleration,
                                launch_initial_state, truth_dynamics)
from ps_guidance.realtime.ascent_coast_guidance import AscentCoastGuidanceConfig, AscentCoastGuidanceProblem
from ps_guidance.realtime.ascent_guidance import AscentGuidanceProblem
from ps_guidance.realtime.engine import GuidanceEngine
from ps_guidance.realtime.types import CommandStatus, MeasuredState

from .cases import FlightCase

LEFT_LIMIT_S = 1e-9   # s: RK4 end stages are evaluated this much inside the step (one-sided limits at jumps)


@dataclass(eq=False)
class FlightResult:
    """A flown trajectory with everything the report needs."""

    case: FlightCase
    times: np.ndarray                  # s, every integration step
    states: np.ndarray                 # (n, 7) truth [R, V, m]
    thrust: np.ndarray                 # N, commanded (before dispersion)
    dynamic_pressure: np.ndarray       # Pa, truth
    sensed_acceleration_g: np.ndarray  # |a_sensed| / g0, truth
    command_status: np.ndarray         # CommandStatus value per step
    engine: GuidanceEngine
    preflight: object                  # PlanSnapshot of the pre-flight solve
    end_reason: str
    wall_time_s: float
    mission: object = REA_SINGLE_STAGE_GUIDANCE
    notes: list = field(default_factory=list)

    @property
    def final_state(self) -> np.ndarray:
        return self.states[-1]

    @property
    def final_time(self) -> float:
        return float(self.times[-1])


def _truth_models(case: FlightCase):
    aero = TabularAerodynamics() if case.truth_aero == "tabular" else SimplifiedAerodynamics()
    return UsStandardAtmosphere1976(), aero


def build_engine(case: FlightCase, mission=REA_SINGLE_STAGE_GUIDANCE, preflight=None) -> GuidanceEngine:
    """The engine of ``case``: the burn–coast–burn adapter for an :class:`AscentCoastGuidanceConfig`, the
    single-phase (near/far) one otherwise."""
    if isinstance(case.guidance, AscentCoastGuidanceConfig):
        adapter = AscentCoastGuidanceProblem(mission, case.guidance, preflight=preflight)
    else:
        adapter = AscentGuidanceProblem(mission, case.guidance, preflight=preflight)
    return GuidanceEngine(adapter, case.engine)


def fly(case: FlightCase, *, mission=REA_SINGLE_STAGE_GUIDANCE, engine: GuidanceEngine | None = None,
        progress: bool = False, stop_time: float | None = None, preflight=None) -> FlightResult:
    """Fly ``case`` (see the module docstring). ``stop_time`` ends the flight early (tests)."""
    started = time.perf_counter()
    vehicle = mission.vehicle
    atmosphere, aero = _truth_models(case)
    dispersions = case.dispersions
    dry_mass = vehicle.stage_mass_bounds(0)[0]
    rng = np.random.default_rng(None if case.seed is None else case.seed + 1_000_003)
    start = launch_initial_state(mission.launch_site, vehicle.planet)
    x = np.concatenate([start.position + np.asarray(case.position_error_m),
                        start.velocity + np.asarray(case.velocity_error_m_s), [vehicle.initial_mass]])
    sequence = [0]
    # the air-data noise has its own stream: with or without a sensor, a seed's navigation noise is the same;
    # seeded for the nominal cases too (their flights must be repeatable: the readings are noisy there as well)
    air_rng = np.random.default_rng((0 if case.seed is None else case.seed) + 2_000_003)

    def measure(t: float, x: np.ndarray) -> MeasuredState:
        sequence[0] += 1
        r = x[:3] + rng.normal(0.0, case.nav_position_sigma_m, 3) if case.nav_position_sigma_m else x[:3]
        v = x[3:6] + rng.normal(0.0, case.nav_velocity_sigma_m_s, 3) if case.nav_velocity_sigma_m_s else x[3:6]
        m = x[6] * (1.0 + rng.normal(0.0, case.nav_mass_sigma)) if case.nav_mass_sigma else x[6]
        air = ({} if case.air_data is None else
               case.air_data.readings(t, x, vehicle.planet, atmosphere, dispersions, air_rng))
        return MeasuredState(time=t, position=r, velocity=v, mass=float(m), sequence=sequence[0], extra=air)

    engine = engine or build_engine(case, mission, preflight)
    preflight_snapshot = engine.initialize(measure(0.0, x))

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        command = engine.command_at(t)
        thrust = command.thrust if x[6] > dry_mass else 0.0       # flame-out at propellant depletion
        return truth_dynamics(t, x, np.concatenate([[thrust], command.attitude]), vehicle, atmosphere, aero,
                              dispersions)

    def rk4(t: float, x: np.ndarray, h: float) -> np.ndarray:
        # The first stage reads the commands just after the step's start, the last one just before its end
        # (one-sided limits): a re-plan's command jump falls on a step boundary, up to a rounding ulp either
        # way, and a stage evaluated on the wrong side applies the other plan's thrust to 1/6 of the step
        # (seen: up to 7 cm/s per re-plan in the final burn).
        k1 = rhs(t + LEFT_LIMIT_S, x)
        k2 = rhs(t + 0.5 * h, x + 0.5 * h * k1)
        k3 = rhs(t + 0.5 * h, x + 0.5 * h * k2)
        k4 = rhs(t + h - LEFT_LIMIT_S, x + h * k3)
        return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    omega = vehicle.planet.rotation_rate
    log_t, log_x, log_T, log_q, log_a, log_s = [], [], [], [], [], []

    def record(t: float, x: np.ndarray) -> CommandStatus:
        command = engine.command_at(t)
        thrust = command.thrust if x[6] > dry_mass else 0.0
        derivative = truth_dynamics(t, x, np.concatenate([[thrust], command.attitude]), vehicle, atmosphere, aero,
                                    dispersions)
        g = gravity_acceleration(*x[:3], vehicle.planet.mu)
        sensed = derivative[3:6] - np.asarray(g)
        rx, ry, rz = x[:3]
        wind = (0.0, 0.0, 0.0) if dispersions.wind is None else dispersions.wind(t, rx, ry, rz)
        v_rel = x[3:6] - np.array([-omega * ry, omega * rx, 0.0]) - np.asarray(wind)
        h = float(np.linalg.norm(x[:3])) - vehicle.planet.radius
        rho = atmosphere.density(h) * dispersions.density_scale
        log_t.append(t)
        log_x.append(x.copy())
        log_T.append(thrust)
        log_q.append(0.5 * rho * float(v_rel @ v_rel))
        log_a.append(float(np.linalg.norm(sensed)) / STANDARD_GRAVITY)
        log_s.append(int(command.status))
        return command.status

    t, h = 0.0, case.step_s
    end = min(case.max_time_s, stop_time if stop_time is not None else math.inf)
    next_cycle = case.cycle_s if case.closed_loop else math.inf
    record(t, x)
    end_reason = "max time"
    last_report = time.perf_counter()
    while t < end - 1e-12:
        step = min(h, end - t, next_cycle - t if next_cycle > t else h)
        switch = next((x for x in engine.flown_switches() if x > t + 1e-9), math.inf)
        if switch < t + step:
            # end the step on the engine's off/on switch: RK4 across it (stages on both sides of a thrust
            # jump) delivered the burn's last step with the wrong weight. Seen: a cut-off 22 ms into a
            # 50-ms step flew 8 ms of it, and the apogee came out 1.4 km below the plan (~100 km/s of
            # apogee per second of burn at cut-off).
            step = switch - t
        x_new = rk4(t, x, step)
        status = engine.command_at(t + step).status
        if status == CommandStatus.CUTOFF:
            # bisect for the switch time and end the flight there, on the burning side: a step to ``hi`` (just
            # past the cutoff) read its last RK4 stage with the engine off, which took 1/6 of the partial
            # step's thrust increment (up to -0.33 m/s at the final burn's ~39 m/s^2; seen -0.18 m/s for a
            # cutoff 28 ms into a step). ``lo`` is at most 1e-6 s short of the cutoff: < 4e-5 m/s.
            lo, hi = 0.0, step
            while hi - lo > 1e-6:
                mid = 0.5 * (lo + hi)
                if engine.command_at(t + mid).status == CommandStatus.CUTOFF:
                    hi = mid
                else:
                    lo = mid
            x = rk4(t, x, lo) if lo > 0 else x
            t += lo
            record(t, x)
            end_reason = "cutoff"
            break
        x, t = x_new, t + step
        record(t, x)
        if x[6] <= dry_mass and engine.command_at(t).thrust > 0:
            end_reason = "propellant depleted"
            break
        if t >= next_cycle - 1e-9:
            engine.replan(measure(t, x), case.wall_budget_s)
            next_cycle += case.cycle_s
        if progress and time.perf_counter() - last_report > 5.0:
            last_report = time.perf_counter()
            h_km = (np.linalg.norm(x[:3]) - vehicle.planet.radius) / 1e3
            print(f"  [{case.name}] t = {t:7.1f} s  h = {h_km:7.2f} km  |V| = {np.linalg.norm(x[3:6]):8.2f} m/s  "
                  f"m = {x[6]:9.1f} kg  cycles = {len(engine.records) - 1}", file=sys.stderr, flush=True)
    return FlightResult(case=case, times=np.array(log_t), states=np.array(log_x), thrust=np.array(log_T),
                        dynamic_pressure=np.array(log_q), sensed_acceleration_g=np.array(log_a),
                        command_status=np.array(log_s), engine=engine, preflight=preflight_snapshot,
                        end_reason=end_reason, wall_time_s=time.perf_counter() - started, mission=mission)


def status_counts(result: FlightResult) -> dict[str, int]:
    """Statuses of the engine's re-plans (the pre-flight solve excluded)."""
    counts = Counter(r.status.name for r in result.engine.records[1:])
    return dict(sorted(counts.items()))


__all__ = ["FlightResult", "build_engine", "fly", "status_counts"]
