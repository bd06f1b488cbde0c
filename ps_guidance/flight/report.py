"""Rea's Tables 8.2–8.5 (final orbit and mass, predicted vs actual) and a JSON record of a flight."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ps_guidance.models import orbital_elements, trim_burn_mass_fraction
from ps_guidance.realtime.types import CommandStatus

from .simulator import FlightResult, status_counts

REA_TABLES = {
    # Rea (2001) Tables 8.2-8.5, "Actual (Simulation)" column
    "rea-I": dict(final_altitude_km=390.5578, final_speed_km_s=7.6475, eccentricity=0.0086711,
                  inclination_deg=28.0020, final_mass_fraction=0.042482, trim_mass_fraction=0.042121,
                  final_time_s=None),
    "rea-II": dict(final_altitude_km=245.2063, final_speed_km_s=7.6619, eccentricity=0.047711,
                   inclination_deg=28.0021, final_mass_fraction=0.042473, trim_mass_fraction=0.042319,
                   final_time_s=None),
    "rea-III": dict(final_altitude_km=400.0006, final_speed_km_s=7.6725, eccentricity=1.5356e-05,
                    inclination_deg=28.0000, final_mass_fraction=0.042176, trim_mass_fraction=0.042175,
                    final_time_s=1496.0),
    "rea-IV": dict(final_altitude_km=399.9926, final_speed_km_s=7.6122, eccentricity=0.015698,
                   inclination_deg=28.0048, final_mass_fraction=0.041062, trim_mass_fraction=0.040228,
                   final_time_s=1720.0),
}
REA_PREDICTED = dict(final_altitude_km=400.0, final_speed_km_s=7.6726, eccentricity=0.0, inclination_deg=28.0,
                     final_mass_fraction=0.042077, final_time_s=956.0)


@dataclass(frozen=True)
class FlightReport:
    case: str
    description: str
    end_reason: str
    final_altitude_km: float
    final_speed_km_s: float
    eccentricity: float
    inclination_deg: float
    final_mass_fraction: float
    trim_mass_fraction: float
    final_time_s: float
    max_q_pa: float
    max_sensed_accel_g: float
    cycles: int
    solve_time_median_s: float
    solve_time_p99_s: float
    replan_wall_median_s: float
    replan_wall_p99_s: float
    replan_cpu_median_s: float
    replan_cpu_p99_s: float
    deadline_misses: int
    near_feasible_plans: int         # timed-out re-solves flown on their near-feasible iterate (not misses)
    status_counts: dict
    iterations_median: float
    predicted_final_time_s: float
    predicted_mass_fraction: float
    altitude_error_m: float
    speed_error_m_s: float
    inclination_error_deg: float
    seed: int | None
    flight_wall_time_s: float
    # where the path maxima were flown (truth integration steps), and the command status flown at the 4 g one:
    # a timed flight's excursion is often a fallback or near-feasible plan, and timing does not repeat
    max_q_time_s: float = math.nan
    max_sensed_accel_time_s: float = math.nan
    max_sensed_accel_status: str = ""

    def to_json(self) -> dict:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def report_of(result: FlightResult) -> FlightReport:
    mission = result.mission
    planet, target, vehicle = mission.vehicle.planet, mission.target, mission.vehicle
    x = result.final_state
    elements = orbital_elements(x[:3], x[3:6], planet.mu)
    altitude = float(np.linalg.norm(x[:3])) - planet.radius
    speed = float(np.linalg.norm(x[3:6]))
    fraction = float(x[6]) / vehicle.initial_mass
    peak = int(np.argmax(result.sensed_acceleration_g))
    solves = [r for r in result.engine.records[1:] if r.solved]
    solve_times = np.array([r.solve_time_s for r in solves]) if solves else np.array([math.nan])
    walls = np.array([r.wall_time_s for r in solves]) if solves else np.array([math.nan])
    cpus = np.array([r.cpu_time_s for r in solves]) if solves else np.array([math.nan])
    iterations = np.array([r.iterations for r in solves]) if solves else np.array([math.nan])
    pre = result.preflight
    m_index = list(pre.state_names).index("m")
    return FlightReport(
        case=result.case.name, description=result.case.description, end_reason=result.end_reason,
        final_altitude_km=altitude / 1e3, final_speed_km_s=speed / 1e3, eccentricity=float(elements.eccentricity),
        inclination_deg=math.degrees(elements.inclination), final_mass_fraction=fraction,
        trim_mass_fraction=trim_burn_mass_fraction(fraction, target.speed, speed, vehicle.engine.specific_impulse),
        final_time_s=result.final_time, max_q_pa=float(np.max(result.dynamic_pressure)),
        max_sensed_accel_g=float(np.max(result.sensed_acceleration_g)), cycles=len(result.engine.records) - 1,
        solve_time_median_s=float(np.median(solve_times)), solve_time_p99_s=float(np.percentile(solve_times, 99)),
        replan_wall_median_s=float(np.median(walls)), replan_wall_p99_s=float(np.percentile(walls, 99)),
        replan_cpu_median_s=float(np.median(cpus)), replan_cpu_p99_s=float(np.percentile(cpus, 99)),
        deadline_misses=int(sum(r.deadline_missed for r in result.engine.records[1:])),
        near_feasible_plans=int(sum(r.solver_status == "NEAR_FEASIBLE" for r in result.engine.records[1:])),
        status_counts=status_counts(result), iterations_median=float(np.median(iterations)),
        predicted_final_time_s=float(pre.times[-1]),
        predicted_mass_fraction=float(pre.states[-1, m_index]) / vehicle.initial_mass,
        altitude_error_m=altitude - (target.radius - planet.radius), speed_error_m_s=speed - target.speed,
        inclination_error_deg=math.degrees(elements.inclination - target.inclination), seed=result.case.seed,
        flight_wall_time_s=result.wall_time_s, max_q_time_s=float(result.times[int(np.argmax(result.dynamic_pressure))]),
        max_sensed_accel_time_s=float(result.times[peak]),
        max_sensed_accel_status=CommandStatus(int(result.command_status[peak])).name)


def format_table(report: FlightReport, reference_fraction: float | None = None) -> str:
    """The thesis' table layout: predicted (our pre-flight LGL solution) vs actual (our simulation), with
    Rea's published actual column alongside when the case is one of his."""
    rea = REA_TABLES.get(report.case.removesuffix("-dispersed").replace("ours", "rea"))
    head = f"{report.description}\n"
    rows = [("Final Orbit", "Predicted (LGL)", "Actual (sim)", "Rea actual" if rea else ""),
            ("Final Altitude (km)", "400", f"{report.final_altitude_km:.4f}", _f(rea, "final_altitude_km", ".4f")),
            ("Final Velocity (km/s)", "7.6726", f"{report.final_speed_km_s:.4f}", _f(rea, "final_speed_km_s", ".4f")),
            ("Final Eccentricity", "0", f"{report.eccentricity:.5g}", _f(rea, "eccentricity", ".5g")),
            ("Final Inclination (deg)", "28", f"{report.inclination_deg:.4f}", _f(rea, "inclination_deg", ".4f")),
            ("Final Mass Fraction", f"{report.predicted_mass_fraction:.6f}", f"{report.final_mass_fraction:.6f}",
             _f(rea, "final_mass_fraction", ".6f")),
            ("Mass Fraction After Trim Burn", "", f"{report.trim_mass_fraction:.6f}",
             _f(rea, "trim_mass_fraction", ".6f")),
            ("Final Time (s)", f"{report.predicted_final_time_s:.1f}", f"{report.final_time_s:.1f}",
             _f(rea, "final_time_s", ".0f"))]
    widths = [max(len(r[k]) for r in rows) for k in range(4)]
    lines = [head + "  ".join(c.ljust(w) for c, w in zip(rows[0], widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows[1:]]
    lines.append("")
    lines.append(f"max q along the flight {report.max_q_pa / 1e3:.3f} kPa (limit 15) at {report.max_q_time_s:.1f} s, "
                 f"max sensed acceleration {report.max_sensed_accel_g:.3f} g (limit 4) at "
                 f"{report.max_sensed_accel_time_s:.1f} s ({report.max_sensed_accel_status}); end: {report.end_reason}")
    lines.append(f"errors: altitude {report.altitude_error_m:+.2f} m, speed {report.speed_error_m_s:+.3f} m/s, "
                 f"inclination {report.inclination_error_deg:+.6f} deg")
    if reference_fraction is not None:
        lines.append(f"mass fraction vs converged open-loop optimum of the truth model ({reference_fraction:.6f}): "
                     f"{100 * (report.final_mass_fraction / reference_fraction - 1):+.3f} %")
    lines.append(f"cycles {report.cycles}, solve time median {1e3 * report.solve_time_median_s:.1f} ms, "
                 f"p99 {1e3 * report.solve_time_p99_s:.1f} ms (whole re-plan: {1e3 * report.replan_wall_median_s:.1f} / "
                 f"{1e3 * report.replan_wall_p99_s:.1f} ms wall, {1e3 * report.replan_cpu_median_s:.1f} / "
                 f"{1e3 * report.replan_cpu_p99_s:.1f} ms CPU), median iterations {report.iterations_median:.0f}, "
                 f"deadline misses {report.deadline_misses} (near-feasible plans flown "
                 f"{report.near_feasible_plans}), statuses {report.status_counts}")
    return "\n".join(lines)


def _f(rea, key, fmt):
    if not rea or rea.get(key) is None:
        return ""
    return format(rea[key], fmt)


__all__ = ["FlightReport", "REA_PREDICTED", "REA_TABLES", "format_table", "report_of"]
