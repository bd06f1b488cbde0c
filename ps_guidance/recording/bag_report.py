"""Summary and figures straight from a recorded bag (``ps-guidance report BAG``).

Decodes the bag with the ``mcap_ros2`` reader (embedded schemas: no ROS needed) and builds:

* the run summary (the latched ``/sim/summary`` the simulator published, in the rows of Rea's Tables
  8.2-8.5 when the scenario has them), plus guidance statistics from the bag itself: commands per status,
  plans, solve-time median/p99 and iterations from ``/guidance/plan``;
* PNG figures: altitude, speed, mass, thrust (commanded), Euler angles of the commanded attitude (thesis
  z-y-x sequence), dynamic pressure and sensed acceleration of the flown trajectory (recomputed from the
  recorded states and commands with the same physics models as the simulator: US 1976 atmosphere,
  co-rotating air, the commanded thrust), and predicted-vs-actual altitude (every plan's node states against
  the flown states).
"""
from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

STATUS_NAMES = {0: "OK", 1: "FALLBACK_PREVIOUS_PLAN", 2: "SOLVER_FAILED", 3: "INFEASIBLE_RELAXED",
                4: "STALE_STATE", 5: "COAST", 6: "CUTOFF", 7: "WAITING", 8: "INVALID_STATE"}


@dataclass
class FlightRecord:
    state_time: np.ndarray         # s mission time
    position: np.ndarray           # (n, 3) m
    velocity: np.ndarray           # (n, 3) m/s
    mass: np.ndarray               # (n,) kg
    command_time: np.ndarray       # s (stamp of the command = time it is valid for)
    thrust: np.ndarray             # N
    attitude: np.ndarray           # (k, 4) x, y, z, w
    statuses: Counter
    plans: list                    # decoded GuidancePlan messages
    summary: dict


def load_flight(bag: str | Path) -> FlightRecord:
    from mcap_ros2.reader import read_ros2_messages

    bag = Path(bag)
    files = sorted(bag.glob("*.mcap"))
    if not (bag / "metadata.yaml").is_file() or not files:
        raise FileNotFoundError(f"{bag} is not a bag directory (metadata.yaml and an .mcap file expected)")
    states, commands, plans, summary = {}, [], [], {}
    for item in read_ros2_messages(str(files[0])):
        topic, msg = item.channel.topic, item.ros_msg
        if topic == "/vehicle/state":
            states[msg.sequence] = msg
        elif topic == "/guidance/command":
            commands.append(msg)
        elif topic == "/guidance/plan":
            plans.append(msg)
        elif topic == "/sim/summary":
            summary = json.loads(msg.data)
    ordered = [states[k] for k in sorted(states)]
    answered = {}
    for c in commands:                          # the command that answered each state (first one)
        answered.setdefault(c.state_sequence, c)
    flown = [answered[k] for k in sorted(answered) if k in states]
    return FlightRecord(
        state_time=np.array([s.mission_time for s in ordered]),
        position=np.array([[s.position.x, s.position.y, s.position.z] for s in ordered]).reshape(-1, 3),
        velocity=np.array([[s.velocity.x, s.velocity.y, s.velocity.z] for s in ordered]).reshape(-1, 3),
        mass=np.array([s.mass for s in ordered]),
        command_time=np.array([states[c.state_sequence].mission_time for c in flown]),
        thrust=np.array([c.thrust for c in flown]),
        attitude=np.array([[c.attitude.x, c.attitude.y, c.attitude.z, c.attitude.w] for c in flown]).reshape(-1, 4),
        statuses=Counter(STATUS_NAMES.get(c.status, str(c.status)) for c in commands),
        plans=plans, summary=summary)


def air_data(record: FlightRecord) -> tuple[np.ndarray, np.ndarray]:
    """(q Pa, sensed acceleration g) at each recorded state, with the simulator's physics (launch scenarios):
    US 1976 atmosphere (nominal density) and the truth aerodynamics named in the run summary."""
    from ps_guidance.models import (EARTH_REA, STANDARD_GRAVITY, SimplifiedAerodynamics, TabularAerodynamics,
                                    UsStandardAtmosphere1976, flight_quantities)

    atmosphere = UsStandardAtmosphere1976()
    aero = TabularAerodynamics() if record.summary.get("truth_aero") == "tabular" else SimplifiedAerodynamics()
    q = np.zeros(len(record.state_time))
    accel = np.zeros(len(record.state_time))
    thrust_at = np.interp(record.state_time, record.command_time, record.thrust) if len(record.thrust) else q
    for i, (r, v, m) in enumerate(zip(record.position, record.velocity, record.mass)):
        j = min(np.searchsorted(record.command_time, record.state_time[i]), len(record.attitude) - 1)
        attitude = record.attitude[j] if len(record.attitude) else np.array([0.0, 0.0, 0.0, 1.0])
        fq = flight_quantities(tuple(r), tuple(v), m, thrust_at[i], tuple(attitude), planet=EARTH_REA,
                               atmosphere=atmosphere, aerodynamics=aero)
        q[i] = fq.dynamic_pressure
        accel[i] = math.sqrt(sum(a * a for a in fq.sensed_acceleration)) / STANDARD_GRAVITY
    return q, accel


def plan_statistics(plans: list) -> dict:
    times = np.array([p.solve_time for p in plans]) if plans else np.array([])
    return {"plans": len(plans),
            "solve_time_median_s": float(np.median(times)) if len(times) else None,
            "solve_time_p99_s": float(np.percentile(times, 99)) if len(times) else None,
            "iterations_median": float(np.median([p.iterations for p in plans])) if plans else None,
            "plan_statuses": dict(Counter(STATUS_NAMES.get(p.status, str(p.status)) for p in plans))}


def write_figures(record: FlightRecord, out: Path, planet_radius: float, launch: bool) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ps_guidance.models.attitude import euler_zyx_from_quaternion

    out.mkdir(parents=True, exist_ok=True)
    files = []
    t = record.state_time
    altitude_km = (np.linalg.norm(record.position, axis=1) - planet_radius) / 1e3

    def save(fig, name):
        path = out / name
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(str(path))

    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    axes[0, 0].plot(t, altitude_km)
    axes[0, 0].set(xlabel="time, s", ylabel="altitude, km", title="Altitude")
    axes[0, 1].plot(t, np.linalg.norm(record.velocity, axis=1) / 1e3)
    axes[0, 1].set(xlabel="time, s", ylabel="inertial speed, km/s", title="Velocity")
    axes[1, 0].plot(t, record.mass / 1e3)
    axes[1, 0].set(xlabel="time, s", ylabel="mass, t", title="Mass")
    axes[1, 1].step(record.command_time, record.thrust / 1e3, where="post")
    axes[1, 1].set(xlabel="time, s", ylabel="commanded thrust, kN", title="Thrust")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    save(fig, "trajectory.png")

    if len(record.attitude):
        euler = np.degrees(np.array([euler_zyx_from_quaternion(q) for q in record.attitude]))
        fig, ax = plt.subplots(figsize=(8, 4))
        for k, name in enumerate(("yaw Ψ", "pitch Θ", "roll Φ")):
            ax.plot(record.command_time, np.unwrap(euler[:, k], period=360.0), label=name)
        ax.set(xlabel="time, s", ylabel="deg", title="Commanded attitude, Euler angles (z-y-x, body to inertial)")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "euler_angles.png")

    if launch:
        q, accel = air_data(record)
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        axes[0].plot(t, q / 1e3)
        axes[0].axhline(15.0, color="r", ls="--", label="limit 15 kPa")
        axes[0].set(xlabel="time, s", ylabel="q, kPa", title="Dynamic pressure (flown)")
        axes[1].plot(t, accel)
        axes[1].axhline(4.0, color="r", ls="--", label="limit 4 g")
        axes[1].set(xlabel="time, s", ylabel="g", title="Sensed acceleration (flown)")
        for ax in axes:
            ax.legend()
            ax.grid(alpha=0.3)
        save(fig, "path_limits.png")

    if record.plans:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax.plot(t, altitude_km, "k", lw=2, label="actual (flown)")
        for i, plan in enumerate(record.plans):
            names = list(plan.state_names)
            states = np.reshape(plan.states, (plan.num_nodes, len(names)))
            position_columns = [k for k, n in enumerate(names) if n.split("[")[0] in ("rx", "ry", "rz")]
            if len(position_columns) == 3:
                alt = (np.linalg.norm(states[:, position_columns], axis=1) - planet_radius) / 1e3
                ax.plot(plan.times, alt, ".", ms=3, alpha=0.5, label="predicted (plan nodes)" if i == 0 else None)
        ax.set(xlabel="time, s", ylabel="altitude, km", title="Predicted (each plan) vs actual altitude")
        ax.legend()
        ax.grid(alpha=0.3)
        save(fig, "predicted_vs_actual.png")
    return files


def report_bag(bag: str | Path, out: str | Path | None = None, plots: bool = True) -> dict:
    record = load_flight(bag)
    launch = record.summary.get("scenario", "").startswith("rea")
    from ps_guidance.models import EARTH_REA
    planet_radius = EARTH_REA.radius if launch else 6_378_137.0
    result = {"bag": str(bag), "states": int(len(record.state_time)), "commands_by_status": dict(record.statuses),
              **plan_statistics(record.plans), "summary": record.summary}
    if launch and len(record.state_time):
        q, accel = air_data(record)
        result["max_q_pa_at_states"] = float(q.max())
        result["max_sensed_accel_g_at_states"] = float(accel.max())
    if plots:
        result["plots"] = write_figures(record, Path(out) if out else Path(bag) / "report", planet_radius, launch)
    return result


def format_report(result: dict) -> str:
    s = result["summary"]
    rows = []
    table = [("Final Altitude (km)", "final_altitude_km", "{:.2f}"), ("Final Speed (km/s)", "final_speed_km_s", "{:.4f}"),
             ("Eccentricity", "eccentricity", "{:.4f}"), ("Inclination (deg)", "inclination_deg", "{:.4f}"),
             ("Final Mass Fraction", "final_mass_fraction", "{:.6f}"),
             ("Mass Fraction After Impulsive Trim Burn", "trim_mass_fraction", "{:.6f}"),
             ("Final Time (s)", "final_time_s", "{:.2f}"), ("Max q (Pa, between nodes)", "max_q_pa", "{:.0f}"),
             ("Max sensed acceleration (g)", "max_sensed_accel_g", "{:.3f}")]
    for label, key, fmt in table:
        if key in s:
            rows.append(f"  {label:<42} {fmt.format(s[key])}")
    rows.append(f"  {'End of run':<42} {s.get('end')}")
    rows.append(f"  {'States / commands by status':<42} {result['states']} / {result['commands_by_status']}")
    if result["plans"]:
        rows.append(f"  {'Plans, solve time median / p99 (s)':<42} {result['plans']}, "
                    f"{result['solve_time_median_s']:.4f} / {result['solve_time_p99_s']:.4f}")
    for path in result.get("plots", []):
        rows.append(f"  figure: {path}")
    return "\n".join(rows)
