"""Truth models the simulator integrates.

Each scenario owns its state vector (x = (r[3] m, v[3] m/s, m kg) for the launch ones), its
right-hand side, how a GuidanceCommand becomes its control, its end
conditions, what it monitors between steps (q, sensed acceleration) and its
summary. Guidance never imports these: it sees only the VehicleState
messages the simulator publishes. The physics comes from
:mod:`ps_guidance.models` (shared with the guidance model, as in Rea's set-up:
the truth differs only by the declared model mismatch and dispersions).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MU_EARTH = 3.986004418e14      # m^3/s^2 (WGS-84)
R_EARTH = 6_378_137.0          # m (WGS-84 equatorial radius)
G0 = 9.80665                   # m/s^2, standard gravity (Isp conversion)


@dataclass(frozen=True)
class VerticalAscent:
    """Point-mass rocket in inverse-square gravity, no atmosphere.

    State x = (r[3] m, v[3] m/s, m kg) in the inertial frame; control = thrust
    vector (N, inertial). Starts at rest on the surface on the inertial +X axis.
    Ends at apogee after burnout, on ground impact, or at ``t_final_s``.
    """

    initial_mass_kg: float = 500.0
    dry_mass_kg: float = 200.0
    isp_s: float = 250.0
    t_final_s: float = 120.0

    def initial_state(self) -> np.ndarray:
        return np.array([R_EARTH, 0.0, 0.0, 0.0, 0.0, 0.0, self.initial_mass_kg])

    def derivative(self, t: float, x: np.ndarray, thrust_vector: np.ndarray) -> np.ndarray:
        r, v, m = x[0:3], x[3:6], x[6]
        thrust = float(np.linalg.norm(thrust_vector))
        if m <= self.dry_mass_kg:          # engine cannot burn without propellant
            thrust, thrust_vector = 0.0, np.zeros(3)
        gravity = -MU_EARTH * r / np.linalg.norm(r) ** 3
        accel = gravity + thrust_vector / m
        mdot = -thrust / (self.isp_s * G0)
        return np.concatenate([v, accel, [mdot]])

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        r, v = x[0:3], x[3:6]
        altitude = np.linalg.norm(r) - R_EARTH
        if t >= self.t_final_s - 1e-9:
            return "time limit"
        if t > 1.0 and altitude < 0.0:
            return "ground impact"
        if burnt_out and float(np.dot(r, v)) <= 0.0:
            return "apogee"
        return None

    def summary(self, t: float, x: np.ndarray) -> dict:
        r, v = x[0:3], x[3:6]
        return {"final_time_s": t, "final_altitude_km": (np.linalg.norm(r) - R_EARTH) / 1e3,
                "final_speed_km_s": np.linalg.norm(v) / 1e3, "final_mass_kg": float(x[6]),
                "final_mass_fraction": float(x[6]) / self.initial_mass_kg}

    @property
    def burnout_mass_kg(self) -> float:
        return self.dry_mass_kg

    def control_from_command(self, command) -> np.ndarray:
        """The thrust vector (N, inertial) of a GuidanceCommand."""
        v = command.thrust_vector
        return np.array([v.x, v.y, v.z])

    def monitor(self, t: float, x: np.ndarray, control: np.ndarray) -> tuple[float, float]:
        """(dynamic pressure Pa, sensed acceleration g): no atmosphere here."""
        return 0.0, float(np.linalg.norm(control)) / x[6] / G0


@dataclass(frozen=True)
class ReaSingleStageAscent:
    """Rea (2001) Ch. 8 single-stage vehicle (Table 8.1) in the Ch. 6 truth model.

    Rotating Earth, co-rotating US 1976 atmosphere, inverse-square gravity, thrust along body +X with the
    commanded attitude achieved at once (Rea Ch. 6 assumption 1). ``aero`` selects the truth
    aerodynamics: "tabular" (the generic launcher table; Rea's Cases II/IV mismatch against a guidance
    model with the simplified aero) or "simplified" (Table 7.3; Cases I/III). Control = (T N, qx, qy, qz,
    qw) from the command's thrust and attitude. Ends on guidance CUTOFF, propellant exhaustion, ground
    impact or ``t_final_s``; the summary has the rows of Rea's Tables 8.2-8.5.
    """

    aero: str = "tabular"
    t_final_s: float = 1500.0
    thrust_scale: float = 1.0
    isp_scale: float = 1.0
    density_scale: float = 1.0

    def __post_init__(self):
        from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE, Dispersions, SimplifiedAerodynamics,
                                        TabularAerodynamics, UsStandardAtmosphere1976)

        if self.aero not in ("tabular", "simplified"):
            raise ValueError(f"aero must be 'tabular' or 'simplified', not {self.aero!r}")
        mission = REA_SINGLE_STAGE_GUIDANCE
        object.__setattr__(self, "_mission", mission)
        object.__setattr__(self, "_atmosphere", UsStandardAtmosphere1976())
        object.__setattr__(self, "_aero_model", TabularAerodynamics() if self.aero == "tabular"
                           else SimplifiedAerodynamics())
        object.__setattr__(self, "_dispersions", Dispersions(thrust_scale=self.thrust_scale,
                                                             isp_scale=self.isp_scale,
                                                             density_scale=self.density_scale))

    @property
    def vehicle(self):
        return self._mission.vehicle

    @property
    def burnout_mass_kg(self) -> float:
        return self.vehicle.final_dry_mass

    def initial_state(self) -> np.ndarray:
        from ps_guidance.models import launch_initial_state

        s0 = launch_initial_state(self._mission.launch_site, self.vehicle.planet)
        return np.concatenate([s0.position, s0.velocity, [self.vehicle.initial_mass]])

    def control_from_command(self, command) -> np.ndarray:
        q = command.attitude
        return np.array([command.thrust, q.x, q.y, q.z, q.w])

    def derivative(self, t: float, x: np.ndarray, control: np.ndarray) -> np.ndarray:
        from ps_guidance.models import truth_dynamics

        if x[6] <= self.burnout_mass_kg:           # no propellant: no thrust
            control = np.array([0.0, *control[1:]])
        return truth_dynamics(t, x, control, self.vehicle, self._atmosphere, self._aero_model, self._dispersions)

    def monitor(self, t: float, x: np.ndarray, control: np.ndarray) -> tuple[float, float]:
        from ps_guidance.models import flight_quantities

        thrust = control[0] * self.thrust_scale if x[6] > self.burnout_mass_kg else 0.0
        q = control[1:] / np.linalg.norm(control[1:])
        atm = self._atmosphere
        fq = flight_quantities(tuple(x[0:3]), tuple(x[3:6]), x[6], thrust, tuple(q), planet=self.vehicle.planet,
                               atmosphere=_ScaledDensity(atm, self.density_scale), aerodynamics=self._aero_model)
        return float(fq.dynamic_pressure), float(np.linalg.norm(fq.sensed_acceleration)) / G0

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        altitude = np.linalg.norm(x[0:3]) - self.vehicle.planet.radius
        if t >= self.t_final_s - 1e-9:
            return "time limit"
        if t > 1.0 and altitude < 0.0:
            return "ground impact"
        if burnt_out:
            return "propellant exhausted"
        return None

    def summary(self, t: float, x: np.ndarray) -> dict:
        from ps_guidance.models import orbital_elements, trim_burn_mass_fraction

        planet, target = self.vehicle.planet, self._mission.target
        elements = orbital_elements(x[0:3], x[3:6], planet.mu)
        speed = float(np.linalg.norm(x[3:6]))
        fraction = float(x[6]) / self.vehicle.initial_mass
        return {"final_time_s": t, "final_altitude_km": (np.linalg.norm(x[0:3]) - planet.radius) / 1e3,
                "final_speed_km_s": speed / 1e3, "eccentricity": float(elements.eccentricity),
                "inclination_deg": float(np.degrees(elements.inclination)), "final_mass_kg": float(x[6]),
                "final_mass_fraction": fraction,
                "trim_mass_fraction": trim_burn_mass_fraction(fraction, target.speed, speed,
                                                              self.vehicle.engine.specific_impulse)}


class _ScaledDensity:
    """Atmosphere adapter with dispersed density (speed of sound unchanged)."""

    def __init__(self, base, scale):
        self.base, self.scale = base, scale

    def density(self, h):
        return self.base.density(h) * self.scale

    def speed_of_sound(self, h):
        return self.base.speed_of_sound(h)


PENDULUM_STATE_KEYS = ("x[m]", "v[m/s]", "theta[rad]", "omega[rad/s]")
PENDULUM_FORCE_KEY = "cart_force[N]"


@dataclass
class YanPendulum:
    """Yan (2006) Sec. 2.4 inverted pendulum on a cart, Eqs. 2.93–2.96, written here (the truth owns it).

    State x = (x m, v m/s, theta rad, omega rad/s), theta = 0 upright; a uniform rod of full length L
    pivoted at its lower end; M = m = 0.5 kg, b = 0.1 N s/m, L = 0.6 m, g = 9.8 m/s² (Yan's value).
    Control = (U N, a_v m/s², a_omega rad/s²): the commanded ``cart_force[N]`` clipped to ±3 N and the
    process-noise accelerations of Eq. 2.100 (read as variances 0.1 (m/s²)² and 0.01 (rad/s²)², drawn once
    per cycle and held: docs/yan.md), zero unless ``process_noise``. Published as named extra states
    (x[m], v[m/s], theta[rad], omega[rad/s]); the cart position/velocity also go in position.x/velocity.x,
    mass = M + m. Ends at ``t_final_s`` (or if the pendulum falls past 90°); the summary has the settle
    times of docs/yan.md (|theta| < 1°, |x| < 5 cm, and |x| < 1 cm, each from then on), force extremes and
    the final state, from every integration step.
    """

    t_final_s: float = 10.0
    process_noise: bool = False
    noise_seed: int = 0
    initial_angle_deg: float = 15.0

    CART_MASS = 0.5
    POLE_MASS = 0.5
    FRICTION = 0.1
    LENGTH = 0.6
    GRAVITY = 9.8
    MAX_FORCE = 3.0
    NOISE_STD = (0.1 ** 0.5, 0.01 ** 0.5)       # Eq. 2.100: v and omega accelerations
    PENDULUM_STILL_DEG = 1.0
    CART_HOME_M = 0.05
    CART_HOME_TIGHT_M = 0.01
    burnout_mass_kg = None                      # no propellant
    report_every_s = 1.0

    def __post_init__(self):
        self._rng = np.random.default_rng(self.noise_seed)
        self._history: list[tuple[float, float, float, float]] = []     # (t, x, theta, force)
        self._first_force: float | None = None
        self._commands_without_force = 0

    def initial_state(self) -> np.ndarray:
        x0 = np.array([0.0, 0.0, np.radians(self.initial_angle_deg), 0.0])
        self._history = [(0.0, x0[0], x0[2], 0.0)]
        return x0

    def derivative(self, t: float, x: np.ndarray, control: np.ndarray) -> np.ndarray:
        _, v, theta, omega = x
        force, noise_v, noise_omega = control
        s, c_th = np.sin(theta), np.cos(theta)
        c = self.CART_MASS + self.POLE_MASS - 0.75 * self.POLE_MASS * c_th * c_th
        vdot = (force - self.FRICTION * v - 0.5 * self.POLE_MASS * self.LENGTH * omega * omega * s
                + 0.75 * self.POLE_MASS * self.GRAVITY * c_th * s) / c
        omegadot = 1.5 / self.LENGTH * (c_th * vdot + self.GRAVITY * s)
        return np.array([v, vdot + noise_v, omega, omegadot + noise_omega])

    def control_from_command(self, command) -> np.ndarray:
        controls = dict(zip(command.control_names, command.control_values))
        if PENDULUM_FORCE_KEY in controls:
            force = float(np.clip(controls[PENDULUM_FORCE_KEY], -self.MAX_FORCE, self.MAX_FORCE))
        else:
            force = 0.0
            self._commands_without_force += 1
        if self._first_force is None:
            self._first_force = force
        noise = self._rng.normal(0.0, self.NOISE_STD) if self.process_noise else np.zeros(2)
        return np.array([force, *noise])

    def monitor(self, t: float, x: np.ndarray, control: np.ndarray) -> tuple[float, float]:
        self._history.append((float(t), float(x[0]), float(x[2]), float(control[0])))
        return 0.0, 0.0

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        if t >= self.t_final_s - 1e-9:
            return "time limit"
        if abs(x[2]) > np.pi / 2:
            return "pendulum fell"
        return None

    def vehicle_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, dict[str, float]]:
        """(position, velocity, mass, extra states) of the VehicleState message."""
        return (np.array([x[0], 0.0, 0.0]), np.array([x[1], 0.0, 0.0]), self.CART_MASS + self.POLE_MASS,
                {k: float(v) for k, v in zip(PENDULUM_STATE_KEYS, x)})

    def progress(self, t: float, x: np.ndarray) -> str:
        return f"t={t:6.2f} s  x={x[0]:+.4f} m  theta={np.degrees(x[2]):+7.3f} deg"

    def summary(self, t: float, x: np.ndarray) -> dict:
        h = np.array(self._history)
        times, cart, theta, force = h[:, 0], h[:, 1], h[:, 2], h[:, 3]

        def settle(values, threshold):
            outside = np.flatnonzero(np.abs(values) >= threshold)
            if outside.size == 0:
                return 0.0
            if outside[-1] == values.size - 1:
                return None                     # never settled
            return float(times[outside[-1] + 1])

        late = (lambda values, t0: float(np.max(np.abs(values[times >= t0]))) if np.any(times >= t0) else None)
        return {"final_time_s": t, "initial_force_N": self._first_force,
                "pendulum_settle_s": settle(np.degrees(theta), self.PENDULUM_STILL_DEG),
                "cart_settle_s": settle(cart, self.CART_HOME_M),
                "cart_settle_1cm_s": settle(cart, self.CART_HOME_TIGHT_M),
                "max_abs_force_N": float(np.max(np.abs(force))), "min_force_N": float(force.min()),
                "max_force_N": float(force.max()),
                "max_abs_theta_after_3s_deg": late(np.degrees(theta), 3.0),
                "max_abs_x_after_6s_m": late(cart, 6.0),
                "min_theta_deg": float(np.degrees(theta.min())), "min_x_m": float(cart.min()),
                "final_state": [float(v) for v in x],
                "final_state_names": list(PENDULUM_STATE_KEYS),
                "process_noise": self.process_noise, "noise_seed": self.noise_seed,
                "commands_without_force": self._commands_without_force,
                "thresholds": {"pendulum_still_deg": self.PENDULUM_STILL_DEG, "cart_home_m": self.CART_HOME_M,
                               "cart_home_tight_m": self.CART_HOME_TIGHT_M}}


def rk4_step(f, t: float, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    k1 = f(t, x, u)
    k2 = f(t + h / 2, x + h / 2 * k1, u)
    k3 = f(t + h / 2, x + h / 2 * k2, u)
    k4 = f(t + h, x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


SCENARIOS = {"vertical_ascent": VerticalAscent, "rea_single_stage": ReaSingleStageAscent,
             "yan_pendulum": YanPendulum}
