"""Between-node check with the truth dynamics (Rea Ch. 8: "q_max held at the nodes, violated between them").

Collocation enforces the dynamics and the path limits at the LGL nodes only. This module flies the plan
open loop: it integrates the **numpy truth dynamics** from the planned initial state with the controls
interpolated between the nodes, and reports what a vehicle flying the plan would see:

* max dynamic pressure and max sensed acceleration along the flown trajectory, and their violations of the
  limits (Pa, g);
* terminal errors against the target: altitude [m], speed [m/s], flight-path angle [deg], inclination
  [deg] (3-D), or the final altitude against the planned one (Goddard);
* dense histories (flown and planned) for the Rea-style figures of ``ps-guidance report``.

Truth models per problem family (chosen from the state names, so the core's ``goddard_two_stage`` works
too):

* Goddard (R, V, m; T): :func:`ps_guidance.models.goddard_dynamics` on floats.
* 2-D launch: every coordinate form is flown on the Cartesian model (eq. 4.5, exact mass flow |T|/(g0 Isp))
  with the planned inertial thrust vector as the command.
* 3-D ascent: :func:`ps_guidance.models.truth_dynamics` with the *exact* US 1976 atmosphere and the
  bilinear-table or simplified aerodynamics (``truth_aero``), quaternion from the interpolated components
  (normalised by the truth RHS). Staging is an event: the next phase starts at its planned initial mass.

Controls between nodes: the LGL (barycentric) interpolant of the solution, sampled on a fine grid
(``control_samples`` per phase) and linearly interpolated — the same command a guidance node publishes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ps_guidance.models import (EARTH_REA, REA_PLANAR_LAUNCH, STANDARD_GRAVITY, GODDARD_SINGLE_STAGE,
                                SimplifiedAerodynamics, euler_zyx_from_quaternion, flight_quantities, goddard_dynamics,
                                orbital_elements, truth_dynamics)
from ps_guidance.models import cartesian_dynamics


@dataclass(frozen=True, eq=False)
class BetweenNodeReport:
    """Outcome of :func:`between_node_check` (SI; angles in degrees where named ``_deg``)."""

    family: str
    max_dynamic_pressure: float
    dynamic_pressure_violation: float
    max_sensed_acceleration_g: float
    sensed_acceleration_violation_g: float
    terminal_errors: dict
    node_max_dynamic_pressure: float
    node_max_sensed_acceleration_g: float
    flown: dict = field(repr=False)
    planned: dict = field(repr=False)
    stage_times: tuple = ()

    def as_dict(self) -> dict:
        return {"family": self.family, "max_dynamic_pressure_Pa": self.max_dynamic_pressure,
                "dynamic_pressure_violation_Pa": self.dynamic_pressure_violation,
                "max_sensed_acceleration_g": self.max_sensed_acceleration_g,
                "sensed_acceleration_violation_g": self.sensed_acceleration_violation_g,
                "node_max_dynamic_pressure_Pa": self.node_max_dynamic_pressure,
                "node_max_sensed_acceleration_g": self.node_max_sensed_acceleration_g,
                "terminal_errors": dict(self.terminal_errors)}


def family_of(solution) -> str:
    names = set(solution.phases[0].states)
    if {"rx", "ry", "rz"} <= names:
        return "ascent3d"
    if {"Rx", "Ry"} <= names or "VR" in names or "gamma" in names:
        return "launch2d"
    if {"R", "V", "m"} <= names:
        return "goddard"
    raise ValueError(f"no truth model for states {sorted(names)}")


def _control_function(phase, names, samples: int):
    t = np.linspace(phase.t0, phase.tf, samples)
    values = phase.interpolate(t)
    table = np.vstack([values[n] for n in names])

    def control(time):
        return np.array([np.interp(time, t, row) for row in table])
    return control


def _constant_control(value: np.ndarray):
    def control(time):
        return np.repeat(value[:, None], np.size(time), axis=1) if np.ndim(time) else value.copy()
    return control


def mission_of(solution):
    """The :class:`~ps_guidance.models.AscentMission` a registered Rea 3-D problem was built from (vehicle,
    limits, target), found by the solution's problem name; None for problems outside the registry."""
    from ps_guidance.problems.rea import REA_ENTRIES
    for entry in REA_ENTRIES:
        module = entry.load()
        if getattr(module, "NAME", None) == solution.problem_name and hasattr(module, "MISSION"):
            return module.MISSION
    return None


def _integrate(rhs, t0, tf, y0, samples, rtol):
    t_eval = np.linspace(t0, tf, samples)
    out = solve_ivp(rhs, (t0, tf), y0, method="DOP853", rtol=rtol, atol=1e-9, t_eval=t_eval)
    if not out.success or out.y.shape[1] != samples:
        raise RuntimeError(f"truth integration failed: {out.message}")
    return out.t, out.y


def between_node_check(solution, *, samples: int = 400, control_samples: int = 2000, rtol: float = 1e-9,
                       truth_aero=None, limits=None, target=None, vehicle=None) -> BetweenNodeReport:
    """Fly ``solution`` open loop on the truth model (see module docstring)."""
    family = family_of(solution)
    if family == "goddard":
        return _check_goddard(solution, samples, control_samples, rtol)
    if family == "launch2d":
        return _check_launch2d(solution, samples, control_samples, rtol)
    return _check_ascent3d(solution, samples, control_samples, rtol, truth_aero, limits, target, vehicle)


# ---- Goddard ------------------------------------------------------------------------------------------
def _check_goddard(solution, samples, control_samples, rtol):
    rocket = GODDARD_SINGLE_STAGE
    flown = {k: [] for k in ("time", "altitude", "speed", "mass", "thrust", "dynamic_pressure", "sensed_acceleration_g")}
    planned = {k: [] for k in flown}
    y = None
    for phase in solution.phases:
        control = _control_function(phase, ["T"], control_samples)
        y0 = np.array([phase.states["R"][0], phase.states["V"][0], phase.states["m"][0]])
        if y is not None:
            y0[:2] = y[:2, -1]

        def rhs(t, state):
            return np.array(goddard_dynamics(state[0], state[1], state[2], float(control(t)[0]), rocket))
        t, y = _integrate(rhs, phase.t0, phase.tf, y0, samples, rtol)
        thrust = control(t)[0]
        for store, tt, r, v, m, th in ((flown, t, y[0], y[1], y[2], thrust),
                                       (planned, phase.time, phase.states["R"], phase.states["V"], phase.states["m"],
                                        phase.controls["T"])):
            h = r - rocket.planet.radius
            rho = rocket.atmosphere.density(h)
            drag = 0.5 * rho * v * np.abs(v) * rocket.drag_coefficient * rocket.reference_area
            store["time"].append(tt); store["altitude"].append(h); store["speed"].append(v); store["mass"].append(m)
            store["thrust"].append(th); store["dynamic_pressure"].append(0.5 * rho * v * v)
            store["sensed_acceleration_g"].append(np.abs(th - drag) / m / STANDARD_GRAVITY)
    flown = {k: np.concatenate(v) for k, v in flown.items()}
    planned = {k: np.concatenate(v) for k, v in planned.items()}
    errors = {"altitude_m": float(flown["altitude"][-1] - planned["altitude"][-1]),
              "speed_m_s": float(flown["speed"][-1] - planned["speed"][-1])}
    return BetweenNodeReport("goddard", float(flown["dynamic_pressure"].max()), 0.0,
                             float(flown["sensed_acceleration_g"].max()), 0.0, errors,
                             float(planned["dynamic_pressure"].max()), float(planned["sensed_acceleration_g"].max()),
                             flown, planned, tuple(p.tf for p in solution.phases[:-1]))


# ---- 2-D launch -----------------------------------------------------------------------------------------
def _inertial_thrust_2d(phase, t):
    """Planned thrust as inertial (x, y) components at times ``t`` (x = launch vertical, θ from +x)."""
    v = phase.interpolate(t)
    if "Tx" in v:
        return v["Tx"], v["Ty"]
    if "TR" in v:
        c, s = np.cos(v["theta"]), np.sin(v["theta"])
        return v["TR"] * c - v["Ttheta"] * s, v["TR"] * s + v["Ttheta"] * c
    angle = v["theta"] + 0.5 * np.pi - (v["gamma"] + v["alpha"])
    return v["T"] * np.cos(angle), v["T"] * np.sin(angle)


def _initial_cartesian_2d(phase):
    x = phase.initial()
    if "Rx" in x:
        return np.array([x["Rx"], x["Ry"], x["Vx"], x["Vy"], x["m"]])
    c, s = math.cos(x["theta"]), math.sin(x["theta"])
    if "VR" in x:
        vt = x["R"] * x["omega"] if "omega" in x else x["Vtheta"]
        vr = x["VR"]
    else:
        vr, vt = x["V"] * math.sin(x["gamma"]), x["V"] * math.cos(x["gamma"])
    return np.array([x["R"] * c, x["R"] * s, vr * c - vt * s, vr * s + vt * c, x["m"]])


def _check_launch2d(solution, samples, control_samples, rtol):
    """All three coordinate forms are flown on the same Cartesian truth (eq. 4.5, exact mass flow |T|/(g0 Isp))
    with the planned *inertial* thrust vector as the command (for the normal-tangential form the planned
    thrust angle θ + γ + α, not α relative to the flown velocity, which would be a different, unstable
    command at lift-off)."""
    from ps_guidance.problems.rea._launch2d import trajectory_2d

    vehicle = REA_PLANAR_LAUNCH
    phase = solution.phase("ascent")
    grid = np.linspace(phase.t0, phase.tf, control_samples)
    tx_table, ty_table = _inertial_thrust_2d(phase, grid)

    def command(t):
        return np.interp(t, grid, tx_table), np.interp(t, grid, ty_table)

    def rhs(t, s):
        tx, ty = command(t)
        return np.array(cartesian_dynamics(*s, tx, ty, vehicle)[0])
    t, y = _integrate(rhs, phase.t0, phase.tf, _initial_cartesian_2d(phase), samples, rtol)

    class _Flown:  # a minimal solution-like object so trajectory_2d can evaluate the flown states
        def __init__(self):
            tx, ty = command(t)
            self.values = dict(zip(("Rx", "Ry", "Vx", "Vy", "m"), y))
            self.values.update(Tx=tx, Ty=ty)

        def phase(self, name):
            return self

        def interpolate(self, _):
            return self.values

    flown = trajectory_2d(_Flown(), t)
    flown["time"] = t
    planned = trajectory_2d(solution, phase.time)
    planned["time"] = phase.time
    errors = {"altitude_m": float(flown["altitude"][-1] - vehicle.target_altitude),
              "speed_m_s": float(flown["speed"][-1] - vehicle.target_speed),
              "flight_path_angle_deg": float(np.degrees(flown["flight_path_angle"][-1])),
              "final_mass_kg": float(flown["mass"][-1]), "planned_final_mass_kg": float(planned["mass"][-1])}
    q_lim, a_lim = vehicle.max_dynamic_pressure, vehicle.max_sensed_acceleration_g
    return BetweenNodeReport("launch2d", float(flown["dynamic_pressure"].max()),
                             max(0.0, float(flown["dynamic_pressure"].max()) - q_lim),
                             float(flown["sensed_acceleration_g"].max()),
                             max(0.0, float(flown["sensed_acceleration_g"].max()) - a_lim), errors,
                             float(planned["dynamic_pressure"].max()), float(planned["sensed_acceleration_g"].max()),
                             flown, planned)


# ---- 3-D ascent -----------------------------------------------------------------------------------------
def _quantities_3d(t, y, u, vehicle, atmosphere, aero):
    out = {k: np.empty(t.size) for k in ("altitude", "speed", "mass", "thrust", "dynamic_pressure",
                                         "sensed_acceleration_g", "yaw_deg", "pitch_deg", "roll_deg",
                                         "relative_speed")}
    for i in range(t.size):
        q = u[1:, i] / np.linalg.norm(u[1:, i])
        fq = flight_quantities(tuple(y[0:3, i]), tuple(y[3:6, i]), float(y[6, i]), float(u[0, i]), tuple(q),
                               planet=vehicle.planet, atmosphere=atmosphere, aerodynamics=aero)
        out["altitude"][i] = fq.altitude
        out["dynamic_pressure"][i] = fq.dynamic_pressure
        out["sensed_acceleration_g"][i] = math.sqrt(sum(a * a for a in fq.sensed_acceleration)) / STANDARD_GRAVITY
        out["relative_speed"][i] = math.sqrt(sum(v * v for v in fq.relative_velocity))
    out["speed"] = np.linalg.norm(y[3:6], axis=0)
    out["mass"] = y[6].copy()
    out["thrust"] = u[0].copy()
    yaw, pitch, roll = euler_zyx_from_quaternion((u[1:] / np.linalg.norm(u[1:], axis=0)).T)
    out["yaw_deg"], out["pitch_deg"], out["roll_deg"] = (np.degrees(np.unwrap(a)) for a in (yaw, pitch, roll))
    return out


def _check_ascent3d(solution, samples, control_samples, rtol, truth_aero, limits, target, vehicle):
    from ps_guidance.models import REA_TARGET_400KM_28DEG, PathLimits
    from ps_guidance.problems.rea._ascent3d import exact_atmosphere

    mission = mission_of(solution)
    limits = limits or (mission.limits if mission is not None else PathLimits())
    target = target or (mission.target if mission is not None else REA_TARGET_400KM_28DEG)
    if vehicle is None:
        if mission is not None:
            vehicle = mission.vehicle
        else:   # a 3-D problem outside the registry: guess from the phase count
            from ps_guidance.models import REA_SINGLE_STAGE_VEHICLE, REA_TWO_STAGE_VEHICLE
            vehicle = REA_SINGLE_STAGE_VEHICLE if len(solution.phases) == 1 else REA_TWO_STAGE_VEHICLE
    aero = truth_aero or SimplifiedAerodynamics()
    atmosphere = exact_atmosphere()
    names_x = ["rx", "ry", "rz", "vx", "vy", "vz", "m"]
    names_u = ["T", "qx", "qy", "qz", "qw"]
    flown_parts, planned_parts = [], []
    y = None
    held_attitude, t = None, None
    for phase in solution.phases:
        if "T" in phase.controls:
            control = _control_function(phase, names_u, control_samples)
        else:
            # A coast phase (burn-coast-burn formulations): no controls, engine off. The attitude only
            # matters through aerodynamics; hold the previous phase's last commanded attitude.
            attitude = held_attitude if held_attitude is not None else np.array([0.0, 0.0, 0.0, 1.0])
            control = _constant_control(np.concatenate([[0.0], attitude]))
        y0 = np.array([phase.states[n][0] if n in phase.states else np.nan for n in names_x])
        if y is not None and phase.t0 > t[-1] + 1e-6:
            # A gap between phases (an exact Kepler coast with no nodes, ascent_single_stage_coast): the
            # engine is off; fly it on the truth model with the last attitude held.
            coast_control = _constant_control(np.concatenate([[0.0], held_attitude]))

            def coast_rhs(time, s):
                return truth_dynamics(time, s, coast_control(time), vehicle, atmosphere, aero)
            gap_samples = max(20, samples // 4)
            t, y = _integrate(coast_rhs, t[-1], phase.t0, y[:, -1], gap_samples, rtol)
            flown_parts.append((t, _quantities_3d(t, y, coast_control(t), vehicle, atmosphere, aero)))
        if y is not None:
            y0[:6] = y[:6, -1]
            if not np.isfinite(y0[6]):
                y0[6] = y[6, -1]

        def rhs(t, s):
            return truth_dynamics(t, s, control(t), vehicle, atmosphere, aero)
        t, y = _integrate(rhs, phase.t0, phase.tf, y0, samples, rtol)
        u = control(t)
        flown_parts.append((t, _quantities_3d(t, y, u, vehicle, atmosphere, aero)))
        held_attitude = u[1:, -1]
        yp = np.vstack([phase.states[n] if n in phase.states else np.interp(phase.time, t, y[i])
                        for i, n in enumerate(names_x)])
        up = (np.vstack([phase.controls[n] for n in names_u]) if "T" in phase.controls
              else control(phase.time))
        planned_parts.append((phase.time, _quantities_3d(phase.time, yp, up, vehicle, atmosphere, aero)))
    flown = {k: np.concatenate([p[1][k] for p in flown_parts]) for k in flown_parts[0][1]}
    flown["time"] = np.concatenate([p[0] for p in flown_parts])
    planned = {k: np.concatenate([p[1][k] for p in planned_parts]) for k in planned_parts[0][1]}
    planned["time"] = np.concatenate([p[0] for p in planned_parts])
    elements = orbital_elements(y[0:3, -1], y[3:6, -1], vehicle.planet.mu)
    errors = {"altitude_m": float(elements.radius - target.radius),
              "speed_m_s": float(elements.speed - target.speed),
              "flight_path_angle_deg": float(np.degrees(elements.flight_path_angle - target.flight_path_angle)),
              "inclination_deg": float(np.degrees(elements.inclination - target.inclination)),
              "eccentricity": float(elements.eccentricity),
              "final_mass_fraction": float(y[6, -1] / vehicle.initial_mass),
              "planned_mass_fraction": float(solution.phases[-1].states["m"][-1] / vehicle.initial_mass)}
    q_lim, a_lim = limits.max_dynamic_pressure, limits.max_sensed_acceleration_g
    return BetweenNodeReport("ascent3d", float(flown["dynamic_pressure"].max()),
                             max(0.0, float(flown["dynamic_pressure"].max()) - q_lim),
                             float(flown["sensed_acceleration_g"].max()),
                             max(0.0, float(flown["sensed_acceleration_g"].max()) - a_lim), errors,
                             float(planned["dynamic_pressure"].max()), float(planned["sensed_acceleration_g"].max()),
                             flown, planned, tuple(p.tf for p in solution.phases[:-1]))
