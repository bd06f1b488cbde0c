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
    air_data: bool = False
    noise_seed: int = 0

    def __post_init__(self):
        from ps_guidance.models import (REA_SINGLE_STAGE_GUIDANCE, AirDataSensor, Dispersions, SimplifiedAerodynamics,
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
        # the flush air-data system (dynamic pressure and airspeed readings with its errors), when fitted
        object.__setattr__(self, "_air_data", AirDataSensor() if self.air_data else None)
        object.__setattr__(self, "_air_data_rng", np.random.default_rng(self.noise_seed + 2_000_003))

    @property
    def vehicle(self):
        return self._mission.vehicle

    def vehicle_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, dict[str, float]]:
        """(position, velocity, mass, extra) of the VehicleState message: the truth state, and with ``air_data``
        the sensor's readings (``dynamic_pressure[Pa]``, ``airspeed[m/s]``; none in thin air). No wind here."""
        readings = ({} if self._air_data is None else
                    self._air_data.readings(0.0, x, self.vehicle.planet, self._atmosphere, self._dispersions,
                                            self._air_data_rng))
        return x[0:3], x[3:6], float(x[6]), readings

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

    def engine_off(self, control: np.ndarray) -> np.ndarray:
        """``control`` with the engine off (a command's ``engine_off_time`` inside a cycle)."""
        return np.array([0.0, *control[1:]])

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
    mass = M + m. ``measurement_noise`` adds the Eq. 2.101 errors (deg converted to rad) to what is
    published, never to the truth the summary is computed from. Ends at ``t_final_s`` (or if the pendulum falls past 90°); the summary has the settle
    times of docs/yan.md (|theta| < 1°, |x| < 5 cm, and |x| < 1 cm, each from then on), force extremes and
    the final state, from every integration step.
    """

    t_final_s: float = 10.0
    process_noise: bool = False
    noise_seed: int = 0
    initial_angle_deg: float = 15.0
    measurement_noise: bool = False

    CART_MASS = 0.5
    POLE_MASS = 0.5
    FRICTION = 0.1
    LENGTH = 0.6
    GRAVITY = 9.8
    MAX_FORCE = 3.0
    NOISE_STD = (0.1 ** 0.5, 0.01 ** 0.5)       # Eq. 2.100: v and omega accelerations
    # Eq. 2.101: variances 0.0005 m², 1e-7 (m/s)², 0.06 deg², 3e-6 (deg/s)² of the four measured states
    MEASUREMENT_STD = tuple(np.sqrt([0.0005, 1e-7, 0.06 * (np.pi / 180) ** 2, 3e-6 * (np.pi / 180) ** 2]))
    PENDULUM_STILL_DEG = 1.0
    CART_HOME_M = 0.05
    CART_HOME_TIGHT_M = 0.01
    burnout_mass_kg = None                      # no propellant
    report_every_s = 1.0

    def __post_init__(self):
        self._rng = np.random.default_rng(self.noise_seed)
        # a separate stream, so switching measurement noise on does not change the process-noise draws
        self._measurement_rng = np.random.default_rng([self.noise_seed, 2101])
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
        """(position, velocity, mass, extra states) of the VehicleState message: the truth, plus the Eq. 2.101
        measurement errors when ``measurement_noise`` (one draw per published state; the summary keeps the
        truth)."""
        measured = x + (self._measurement_rng.normal(0.0, self.MEASUREMENT_STD) if self.measurement_noise else 0.0)
        return (np.array([measured[0], 0.0, 0.0]), np.array([measured[1], 0.0, 0.0]),
                self.CART_MASS + self.POLE_MASS, {k: float(v) for k, v in zip(PENDULUM_STATE_KEYS, measured)})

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
                "process_noise": self.process_noise, "measurement_noise": self.measurement_noise,
                "noise_seed": self.noise_seed,
                "commands_without_force": self._commands_without_force,
                "thresholds": {"pendulum_still_deg": self.PENDULUM_STILL_DEG, "cart_home_m": self.CART_HOME_M,
                               "cart_home_tight_m": self.CART_HOME_TIGHT_M}}


# ---- Yan (2006) Ch. III: magnetically actuated attitude, written here from the thesis (the truth owns it) ----
DIPOLE_KEYS = ("dipole_x[A*m^2]", "dipole_y[A*m^2]", "dipole_z[A*m^2]")     # torque rods along body x, y, z
EARTH_RATE = 7.2921159e-5            # rad/s
DIPOLE_STRENGTH = 7.943e15           # T m³, μ_f (Yan Sec. 3.2.1)
MASS_NOT_MODELLED_KG = 1.0           # attitude-only scenarios: VehicleState.mass must be positive; not NPSAT1's mass


def _orbit_axes(r_hat: np.ndarray, h_hat: np.ndarray) -> np.ndarray:
    """Columns = orbit-frame (LVLH) axes in inertial coordinates: z nadir (−r̂), y = −orbit normal,
    x = y × z (along-track on a circular orbit). Yan's orbit frame, Eq. 3.18, built from the geometry."""
    z = -r_hat
    y = -h_hat
    return np.column_stack([np.cross(y, z), y, z])


def _hamilton_matrix(q: np.ndarray) -> np.ndarray:
    """Hamilton rotation matrix of (x, y, z, w) (normalised first)."""
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _quaternion_rate(q: np.ndarray, w: np.ndarray) -> np.ndarray:
    """q̇ = ½ q ⊗ (ω, 0) for the Hamilton (x, y, z, w) quaternion of body -> reference frame, ω in body axes
    relative to that frame (identical to Yan's Eqs. 3.13–3.16 with q1..q4 = x, y, z, w)."""
    x, y, z, s = q
    return 0.5 * np.array([s * w[0] + y * w[2] - z * w[1], s * w[1] + z * w[0] - x * w[2],
                           s * w[2] + x * w[1] - y * w[0], -x * w[0] - y * w[1] - z * w[2]])


def _dipole_command(command, max_dipole: float, missing: list) -> np.ndarray:
    controls = dict(zip(command.control_names, command.control_values))
    if not all(k in controls for k in DIPOLE_KEYS):
        missing.append(int(command.state_sequence))
        return np.zeros(3)
    return np.clip([controls[k] for k in DIPOLE_KEYS], -max_dipole, max_dipole)


@dataclass
class YanNpsat1Slew:
    """NPSAT1 rest-to-rest magnetic slew (Yan 2006 Sec. 3.3, Table 3.1): rigid body with the torque-rod
    torque m × B and nothing else (Yan's slew model has no gravity gradient).

    Circular orbit 560 km, 35.4°, Ω = 0; t = orbit time since the ascending node (the mission time on the
    wire). Field: tilted dipole rotating with the Earth (Eqs. 3.1–3.3), μ_f = 7.943e15 T m³, θ'_m = 168.6°,
    φ'_m = 109.3° (Wertz App. H), α_G0 = ``greenwich_deg`` (13.3°, docs/yan.md). Inertia (5, 5.1, 2) kg m²;
    dipoles ``dipole_x/y/z[A*m^2]`` clipped to ±30 A m² and held over the cycle.

    State x = (ω body inertial rate, rad/s; q Hamilton (x, y, z, w) body -> orbit frame = Yan's scalar-last
    q of Eq. 3.17). Starts at ``start_time_s`` at rest in the orbit frame (q = identity); the target is the
    180° yaw: q_f = (0, 0, sin 90°, cos 90°) at rest in the orbit frame. Published: attitude body -> inertial,
    angular_velocity ω, position/velocity on the orbit, and the extras w1..w3[rad/s], q1..q4[-] (the
    orbit-relative quaternion guidance plans with). Ends at guidance CUTOFF (the planned slew end) or
    ``t_final_s`` after the start; the summary has the pointing and rate errors at the end.
    """

    t_final_s: float = 600.0             # s after the start
    start_time_s: float = 1085.73        # the free-t0 optimum of ``ps-guidance fly npsat1-slew``
    greenwich_deg: float = 13.3
    slew_angle_deg: float = 180.0

    ALTITUDE = 560e3
    INCLINATION_DEG = 35.4
    INERTIA = (5.0, 5.1, 2.0)
    MAX_DIPOLE = 30.0
    DIPOLE_COELEVATION_DEG = 168.6
    DIPOLE_LONGITUDE_DEG = 109.3
    STATE_KEYS = ("w1[rad/s]", "w2[rad/s]", "w3[rad/s]", "q1[-]", "q2[-]", "q3[-]", "q4[-]")
    burnout_mass_kg = None
    report_every_s = 20.0

    def __post_init__(self):
        self.radius = R_EARTH + self.ALTITUDE
        self.orbit_rate = float(np.sqrt(MU_EARTH / self.radius ** 3))
        half = np.radians(self.slew_angle_deg) / 2
        self.target = np.array([0.0, 0.0, np.sin(half), np.cos(half)])
        self._history: list[tuple[float, float, float]] = []     # (t, pointing error deg, rate error deg/s)
        self._max_dipole_seen = 0.0
        self._missing_dipoles: list[int] = []

    # -- orbit and field ----------------------------------------------------------------------------
    def orbit(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position m, velocity m/s, orbit axes as columns), inertial frame: X to the ascending node."""
        u = self.orbit_rate * t
        i = np.radians(self.INCLINATION_DEG)
        r_hat = np.array([np.cos(u), np.sin(u) * np.cos(i), np.sin(u) * np.sin(i)])
        along = np.array([-np.sin(u), np.cos(u) * np.cos(i), np.cos(u) * np.sin(i)])
        h_hat = np.cross(r_hat, along)
        return self.radius * r_hat, self.radius * self.orbit_rate * along, _orbit_axes(r_hat, h_hat)

    def field_inertial(self, t: float, r_hat: np.ndarray) -> np.ndarray:
        """Tilted dipole (T) at direction r̂ and time t: B = μ_f/R³ (3 (p̂·r̂) r̂ − p̂)."""
        theta = np.radians(self.DIPOLE_COELEVATION_DEG)
        alpha = np.radians(self.greenwich_deg + self.DIPOLE_LONGITUDE_DEG) + EARTH_RATE * t
        p_hat = np.array([np.sin(theta) * np.cos(alpha), np.sin(theta) * np.sin(alpha), np.cos(theta)])
        return DIPOLE_STRENGTH / self.radius ** 3 * (3.0 * (p_hat @ r_hat) * r_hat - p_hat)

    def body_field(self, t: float, q: np.ndarray) -> np.ndarray:
        position, _, axes = self.orbit(t)
        b_orbit = axes.T @ self.field_inertial(t, position / self.radius)
        return _hamilton_matrix(q).T @ b_orbit

    def relative_rate(self, x: np.ndarray) -> np.ndarray:
        """ω_B/O (body axes): the inertial rate minus the orbit frame's (0, −ω0, 0) seen in the body."""
        return x[0:3] - _hamilton_matrix(x[3:7]).T @ np.array([0.0, -self.orbit_rate, 0.0])

    # -- scenario protocol ----------------------------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        x0 = np.array([0.0, -self.orbit_rate, 0.0, 0.0, 0.0, 0.0, 1.0])
        self._history = [(self.start_time_s, self.pointing_error_deg(x0), self.rate_error_deg_s(x0))]
        return x0

    def derivative(self, t: float, x: np.ndarray, dipole: np.ndarray) -> np.ndarray:
        w, q = x[0:3], x[3:7]
        inertia = np.array(self.INERTIA)
        torque = np.cross(dipole, self.body_field(t, q))
        wdot = (torque - np.cross(w, inertia * w)) / inertia
        return np.concatenate([wdot, _quaternion_rate(q, self.relative_rate(x))])

    def control_from_command(self, command) -> np.ndarray:
        dipole = _dipole_command(command, self.MAX_DIPOLE, self._missing_dipoles)
        self._max_dipole_seen = max(self._max_dipole_seen, float(np.max(np.abs(dipole))))
        return dipole

    def monitor(self, t: float, x: np.ndarray, control: np.ndarray) -> tuple[float, float]:
        self._history.append((float(t), self.pointing_error_deg(x), self.rate_error_deg_s(x)))
        return 0.0, 0.0

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        return "time limit" if t >= self.start_time_s + self.t_final_s - 1e-9 else None

    def pointing_error_deg(self, x: np.ndarray) -> float:
        q = x[3:7] / np.linalg.norm(x[3:7])
        return float(np.degrees(2.0 * np.arccos(min(1.0, abs(float(q @ self.target))))))

    def rate_error_deg_s(self, x: np.ndarray) -> float:
        return float(np.degrees(np.linalg.norm(self.relative_rate(x))))

    def message_fields(self, t: float, x: np.ndarray) -> dict:
        position, velocity, axes = self.orbit(t)
        body_to_inertial = axes @ _hamilton_matrix(x[3:7])
        from ps_guidance.models.attitude import quaternion_from_matrix

        return {"position": position, "velocity": velocity, "mass": MASS_NOT_MODELLED_KG,
                "attitude": quaternion_from_matrix(body_to_inertial), "angular_velocity": x[0:3],
                "extra": {k: float(v) for k, v in zip(self.STATE_KEYS, x)}}

    def progress(self, t: float, x: np.ndarray) -> str:
        return (f"t={t:8.2f} s  pointing error {self.pointing_error_deg(x):7.3f} deg  "
                f"rate error {self.rate_error_deg_s(x):.2e} deg/s")

    def summary(self, t: float, x: np.ndarray) -> dict:
        h = np.array(self._history)
        below = np.flatnonzero(h[:, 1] < 1.0)
        return {"final_time_s": t, "start_time_s": self.start_time_s, "slew_time_s": t - self.start_time_s,
                "final_pointing_error_deg": self.pointing_error_deg(x),
                "final_rate_error_deg_s": self.rate_error_deg_s(x),
                "first_within_1deg_s": float(h[below[0], 0] - self.start_time_s) if below.size else None,
                "max_abs_dipole": self._max_dipole_seen, "commands_without_dipoles": len(self._missing_dipoles),
                "quaternion_norm_error": float(abs(np.linalg.norm(x[3:7]) - 1.0)),
                "final_state": [float(v) for v in x], "final_state_names": list(self.STATE_KEYS)}


@dataclass
class YanMagneticStabilization:
    """Three-axis magnetic stabilisation in an eccentric orbit (Yan 2006 Sec. 3.4, Eqs. 3.49–3.55): nonlinear
    rigid body with the exact gravity-gradient torque and the torque-rod torque m × B.

    Orbit: perigee altitude 560 km (Table 3.2 read as in docs/yan.md), eccentricity ``eccentricity``
    (0.1), t = time from perigee (argument of perigee 0, so u = f), inclination 35.4°, Ω = 0. Field: Eq. 3.8
    in the orbit frame scaled by μ_f/R(t)³ with u = f, i_m = 35.4°, η_m = 0 (assumed, docs/yan.md). Inertia
    Case 1 (5, 5.1, 2) or Case 2 (5.1, 2, 5) kg m² (``inertia_case``). Dipoles ``dipole_x/y/z[A*m^2]``
    clipped to ±30 A m², held over the cycle.

    State y = (φ, θ, ψ 3-2-1 roll, pitch, yaw of the body w.r.t. the orbit frame, rad; ω inertial body rate,
    rad/s). Starts at ``initial_angle_deg`` on every axis with the inertial rate (0, −ω0(0), 0) (offline's start). Published: the extras
    phi/theta/psi[rad], w1..w3[rad/s], attitude body -> inertial, angular_velocity ω, position/velocity on the
    orbit. Ends at ``t_final_s``; the summary has the largest |angles| over the last orbit and per orbit, from
    every integration step and at the state times (where offline samples them).
    """

    t_final_s: float = 15_000.0
    eccentricity: float = 0.1
    inertia_case: int = 1
    initial_angle_deg: float = 0.0

    PERIGEE_ALTITUDE = 560e3
    INCLINATION_DEG = 35.4
    MAGNETIC_INCLINATION_DEG = 35.4
    MAX_DIPOLE = 30.0
    INERTIA_CASES = {1: (5.0, 5.1, 2.0), 2: (5.1, 2.0, 5.0)}
    STATE_KEYS = ("phi[rad]", "theta[rad]", "psi[rad]", "w1[rad/s]", "w2[rad/s]", "w3[rad/s]")
    burnout_mass_kg = None
    report_every_s = 1000.0

    def __post_init__(self):
        if self.inertia_case not in self.INERTIA_CASES:
            raise ValueError(f"inertia_case must be 1 or 2, not {self.inertia_case}")
        self.inertia = np.array(self.INERTIA_CASES[self.inertia_case])
        self.semimajor_axis = (R_EARTH + self.PERIGEE_ALTITUDE) / (1.0 - self.eccentricity)
        self.mean_motion = float(np.sqrt(MU_EARTH / self.semimajor_axis ** 3))
        self.period = 2.0 * np.pi / self.mean_motion
        self._steps: list[tuple[float, float, float, float]] = []     # (t, φ, θ, ψ) every integration step
        self._samples: list[tuple[float, float, float, float]] = []   # at the published state times
        self._dipoles: list[tuple[float, float]] = []                  # (t, max |m_i|) per command
        self._missing_dipoles: list[int] = []

    def kepler(self, t: float) -> tuple[float, float, float]:
        """(radius m, true anomaly rad, orbit rate ḟ rad/s) at time t from perigee."""
        e = self.eccentricity
        mean = self.mean_motion * t
        E = mean
        for _ in range(50):
            step = (E - e * np.sin(E) - mean) / (1.0 - e * np.cos(E))
            E -= step
            if abs(step) < 1e-14:
                break
        radius = self.semimajor_axis * (1.0 - e * np.cos(E))
        f = 2.0 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))
        rate = np.sqrt(MU_EARTH * self.semimajor_axis * (1 - e * e)) / radius ** 2
        return float(radius), float(f), float(rate)

    @staticmethod
    def orbit_to_body(phi: float, theta: float, psi: float) -> np.ndarray:
        """R_bo of the 3-2-1 sequence (yaw ψ, pitch θ, roll φ)."""
        cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
        return np.array([[ct * cp, ct * sp, -st],
                         [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
                         [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])

    def field_orbit(self, radius: float, f: float) -> np.ndarray:
        i_m = np.radians(self.MAGNETIC_INCLINATION_DEG)
        return DIPOLE_STRENGTH / radius ** 3 * np.array([np.cos(f) * np.sin(i_m), -np.cos(i_m),
                                                          2.0 * np.sin(f) * np.sin(i_m)])

    def initial_state(self) -> np.ndarray:
        _, _, rate = self.kepler(0.0)
        angle = np.radians(self.initial_angle_deg)
        y0 = np.array([angle, angle, angle, 0.0, -rate, 0.0])      # inertial rate (0, −ω0, 0), as Yan / offline
        self._steps = [(0.0, *np.degrees(y0[:3]))]
        self._samples = []
        return y0

    def derivative(self, t: float, y: np.ndarray, dipole: np.ndarray) -> np.ndarray:
        phi, theta, psi = y[:3]
        w = y[3:]
        radius, f, rate = self.kepler(t)
        R_bo = self.orbit_to_body(phi, theta, psi)
        p, q, r = w + rate * R_bo[:, 1]                        # ω_B/O = ω − R_bo (0, −ḟ, 0)
        sf, cf = np.sin(phi), np.cos(phi)
        angle_rates = [p + (q * sf + r * cf) * np.tan(theta), q * cf - r * sf, (q * sf + r * cf) / np.cos(theta)]
        nadir = R_bo[:, 2]
        torque = (3.0 * MU_EARTH / radius ** 3 * np.cross(nadir, self.inertia * nadir)
                  + np.cross(dipole, R_bo @ self.field_orbit(radius, f)))
        return np.concatenate([angle_rates, (torque - np.cross(w, self.inertia * w)) / self.inertia])

    def control_from_command(self, command) -> np.ndarray:
        dipole = _dipole_command(command, self.MAX_DIPOLE, self._missing_dipoles)
        self._dipoles.append((float(self._steps[-1][0]), float(np.max(np.abs(dipole)))))
        return dipole

    def monitor(self, t: float, x: np.ndarray, control: np.ndarray) -> tuple[float, float]:
        self._steps.append((float(t), *np.degrees(x[:3])))
        return 0.0, 0.0

    def end_reason(self, t: float, x: np.ndarray, burnt_out: bool) -> str | None:
        return "time limit" if t >= self.t_final_s - 1e-9 else None

    def message_fields(self, t: float, y: np.ndarray) -> dict:
        self._samples.append((float(t), *np.degrees(y[:3])))
        radius, f, rate = self.kepler(t)
        i = np.radians(self.INCLINATION_DEG)
        r_hat = np.array([np.cos(f), np.sin(f) * np.cos(i), np.sin(f) * np.sin(i)])
        along = np.array([-np.sin(f), np.cos(f) * np.cos(i), np.cos(f) * np.sin(i)])
        e = self.eccentricity
        p = self.semimajor_axis * (1 - e * e)
        radial_speed = np.sqrt(MU_EARTH / p) * e * np.sin(f)
        axes = _orbit_axes(r_hat, np.cross(r_hat, along))
        body_to_inertial = axes @ self.orbit_to_body(*y[:3]).T
        from ps_guidance.models.attitude import quaternion_from_matrix

        return {"position": radius * r_hat, "velocity": radial_speed * r_hat + radius * rate * along,
                "mass": MASS_NOT_MODELLED_KG, "attitude": quaternion_from_matrix(body_to_inertial),
                "angular_velocity": y[3:], "extra": {k: float(v) for k, v in zip(self.STATE_KEYS, y)}}

    def progress(self, t: float, y: np.ndarray) -> str:
        roll, pitch, yaw = np.degrees(y[:3])
        return f"t={t:8.0f} s  roll {roll:+7.3f}  pitch {pitch:+7.3f}  yaw {yaw:+7.3f} deg"

    def summary(self, t: float, y: np.ndarray) -> dict:
        steps, samples = np.array(self._steps), np.array(self._samples)

        def last_orbit_max(h):
            late = h[h[:, 0] >= h[-1, 0] - self.period]
            return [float(v) for v in np.max(np.abs(late[:, 1:]), axis=0)]

        orbits = int(np.ceil(steps[-1, 0] / self.period - 1e-9))
        per_orbit = [[float(v) for v in np.max(np.abs(steps[(steps[:, 0] >= k * self.period)
                                                            & (steps[:, 0] < (k + 1) * self.period), 1:]), axis=0)]
                     for k in range(orbits) if np.any((steps[:, 0] >= k * self.period)
                                                      & (steps[:, 0] < (k + 1) * self.period))]
        dipoles = np.array(self._dipoles) if self._dipoles else np.zeros((1, 2))
        late_dipoles = dipoles[dipoles[:, 0] >= steps[-1, 0] - self.period]
        return {"final_time_s": t, "inertia_case": self.inertia_case, "inertia": [float(v) for v in self.inertia],
                "eccentricity": self.eccentricity, "orbit_period_s": self.period,
                "duration_orbits": t / self.period, "initial_angle_deg": self.initial_angle_deg,
                "max_abs_euler_last_orbit_deg": last_orbit_max(steps),
                "max_abs_euler_last_orbit_sampled_deg": last_orbit_max(samples) if samples.size else None,
                "max_abs_euler_per_orbit_deg": per_orbit,
                "max_abs_dipole_last_orbit": float(np.max(late_dipoles[:, 1])) if late_dipoles.size else 0.0,
                "commands_without_dipoles": len(self._missing_dipoles),
                "final_state": [float(v) for v in y], "final_state_names": list(self.STATE_KEYS)}


def rk4_step(f, t: float, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    k1 = f(t, x, u)
    k2 = f(t + h / 2, x + h / 2 * k1, u)
    k3 = f(t + h / 2, x + h / 2 * k2, u)
    k4 = f(t + h, x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


SCENARIOS = {"vertical_ascent": VerticalAscent, "rea_single_stage": ReaSingleStageAscent,
             "yan_pendulum": YanPendulum, "yan_npsat1_slew": YanNpsat1Slew,
             "yan_magnetic": YanMagneticStabilization}
