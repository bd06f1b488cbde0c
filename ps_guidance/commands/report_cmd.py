"""``ps-guidance report PROBLEM [--nodes N] [--out DIR] [--json]``: solve, fly the plan on the truth model,
report, and draw Rea-style figures.

1. Solve the named problem from nothing (App. E guess + bootstrap for the launch problems,
   :func:`ps_guidance.problems.rea.solve_entry`).
2. Between-node check (:mod:`ps_guidance.problems.rea.checks`): integrate the numpy truth dynamics with the
   interpolated controls; report max q and sensed acceleration along the flown path, their violations of
   the limits, and the terminal errors.
3. PNG figures in the style of Rea's (solid line = flown/"actual", dots = LGL nodes/"predicted", dashed
   vertical lines at staging): altitude, velocity, mass, thrust, Euler angles (3-D), q, sensed acceleration.
   matplotlib (Agg) is imported only here.

``--json`` prints one object: problem, nodes, status, success, objective, objective_label, final_time,
iterations (final solve), bootstrap_iterations, solve_time_s, bootstrap_time_s, reference, check (the
:meth:`BetweenNodeReport.as_dict`), plots (file list).
"""
from __future__ import annotations

import json
import math
from pathlib import Path


def register(subparsers) -> None:
    report = subparsers.add_parser("report", help="solve a problem, check it between nodes on the truth model, "
                                                  "plot; or summarise and plot a recorded bag")
    report.add_argument("problem", help="problem name (Rea problems and the main registry), or a bag directory")
    report.add_argument("--nodes", type=int, default=None, help="N = LGL points per phase (thesis convention)")
    report.add_argument("--out", default="report", help="directory for the PNG figures (default ./report)")
    report.add_argument("--json", action="store_true", help="print one JSON object")
    report.add_argument("--d2", action="store_true", default=None, help="force the D² method")
    report.add_argument("--no-plots", action="store_true", help="skip the figures")
    report.add_argument("--truth-aero", choices=("simplified", "tabular"), default="simplified",
                        help="3-D ascents: aerodynamics of the truth flight (tabular = Rea's Case II mismatch; "
                             "the plan always uses the problem's own model)")
    report.set_defaults(func=run_report)


def run_report(args) -> int:
    if Path(args.problem).is_dir():
        return run_bag_report(args)
    from ps_guidance.problems.rea import find_entry, solve_entry
    from ps_guidance.problems.rea.checks import between_node_check

    try:
        entry = find_entry(args.problem)
    except KeyError as error:
        print(error.args[0])
        return 2
    result = solve_entry(entry, args.nodes, second_order=True if args.d2 else None)
    solution = result.solution
    truth_aero = None
    if args.truth_aero == "tabular":
        from ps_guidance.models import TabularAerodynamics
        truth_aero = TabularAerodynamics()
    check = between_node_check(solution, truth_aero=truth_aero)
    module = entry.load()
    reference = getattr(module, "REFERENCE_VALUE", None)
    plots = [] if args.no_plots else write_figures(solution, check, Path(args.out), entry.name)
    report = {
        "problem": entry.name,
        "nodes": {p.name: p.segments[0].n_points for p in solution.phases},
        "status": solution.status.value,
        "success": solution.success,
        "objective": solution.objective,
        "objective_label": getattr(module, "OBJECTIVE_LABEL", "J"),
        "final_time": solution.phases[-1].tf,
        "stage_times": [p.tf for p in solution.phases[:-1]],
        "iterations": solution.iterations,
        "bootstrap_iterations": result.total_iterations,
        "solve_time_s": solution.solve_time_s,
        "bootstrap_time_s": result.total_solve_time_s,
        "reference": reference,
        "reference_source": getattr(module, "REFERENCE_SOURCE", ""),
        "check": check.as_dict(),
        "truth_aero": args.truth_aero,
        "plots": [str(p) for p in plots],
    }
    if args.json:
        print(json.dumps(report, default=float))
    else:
        print(f"{entry.name}: {solution.status.value}  {report['objective_label']} = {solution.objective:.8g}"
              + (f"  (reference {reference:.8g})" if reference is not None else ""))
        print(f"  t_f {report['final_time']:.2f} s" + (f", staging {report['stage_times']}" if report["stage_times"] else ""))
        print(f"  iterations {solution.iterations} (bootstrap total {result.total_iterations}), "
              f"solve {1e3 * solution.solve_time_s:.0f} ms (bootstrap total {result.total_solve_time_s:.2f} s)")
        c = report["check"]
        print(f"  between nodes (truth, {args.truth_aero} aero, open loop): max q {c['max_dynamic_pressure_Pa']:.0f} Pa "
              f"(nodes {c['node_max_dynamic_pressure_Pa']:.0f}, violation {c['dynamic_pressure_violation_Pa']:.0f}), "
              f"max a {c['max_sensed_acceleration_g']:.3f} g (nodes {c['node_max_sensed_acceleration_g']:.3f}, "
              f"violation {c['sensed_acceleration_violation_g']:.3f})")
        print("  terminal errors: " + ", ".join(f"{k} {v:+.4g}" for k, v in c["terminal_errors"].items()))
        if plots:
            print(f"  figures: {args.out}/ ({len(plots)} PNG)")
    return 0 if solution.success else 1


_FIGURES = (
    ("altitude", "altitude", "Altitude (km)", 1e-3),
    ("velocity", "speed", "Inertial velocity (km/s)", 1e-3),
    ("mass", "mass", "Mass (kg)", 1.0),
    ("thrust", "thrust", "Thrust (kN)", 1e-3),
    ("dynamic_pressure", "dynamic_pressure", "Dynamic pressure (kPa)", 1e-3),
    ("sensed_acceleration", "sensed_acceleration_g", "Sensed acceleration (g)", 1.0),
)


def write_figures(solution, check, out: Path, name: str) -> list:
    """One PNG per quantity (Rea's figure style) plus ``<name>_overview.png``; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    flown, planned = check.flown, check.planned
    figures = [f for f in _FIGURES if f[1] in flown]
    if "yaw_deg" in flown:
        figures.append(("euler_angles", ("yaw_deg", "pitch_deg", "roll_deg"), "Euler angles Ψ, Θ, Φ (deg)", 1.0))
    elif "flight_path_angle" in flown:
        figures.append(("flight_path_angle", "flight_path_angle", "Flight-path angle (deg)", 180.0 / math.pi))
    paths = []

    def draw(axis, key, label, factor):
        keys = key if isinstance(key, tuple) else (key,)
        for k, colour in zip(keys, ("C0", "C1", "C2")):
            axis.plot(flown["time"], factor * flown[k], "-", color=colour, lw=1.2, label=f"{k} flown")
            axis.plot(planned["time"], factor * planned[k], "o", color=colour, ms=3.5, mfc="none",
                      label=f"{k} LGL nodes")
        for ts in check.stage_times:
            axis.axvline(ts, color="k", ls="--", lw=0.8)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)

    limits = {"dynamic_pressure": check.family != "goddard", "sensed_acceleration_g": check.family != "goddard"}
    for stem, key, label, factor in figures:
        figure, axis = plt.subplots(figsize=(6.4, 4.0))
        draw(axis, key, label, factor)
        if key == "dynamic_pressure" and limits[key]:
            axis.axhline(factor * (15e3 if check.family == "ascent3d" else 14e3), color="r", lw=0.8, ls=":")
        if key == "sensed_acceleration_g" and limits[key]:
            axis.axhline(4.0 if check.family == "ascent3d" else 3.0, color="r", lw=0.8, ls=":")
        axis.set_xlabel("Time (s)")
        axis.set_title(f"{name}: {label}", fontsize=9)
        if isinstance(key, tuple):
            axis.legend(fontsize=7)
        figure.tight_layout()
        path = out / f"{name}_{stem}.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        paths.append(path)
    figure, axes = plt.subplots(len(figures), 1, figsize=(7, 1.9 * len(figures)), sharex=True)
    for axis, (stem, key, label, factor) in zip(axes, figures):
        draw(axis, key, label, factor)
    axes[-1].set_xlabel("Time (s)")
    figure.suptitle(f"{name}: {solution.summary()}", fontsize=8)
    figure.tight_layout()
    path = out / f"{name}_overview.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    paths.append(path)
    return paths


def run_bag_report(args) -> int:
    """``ps-guidance report BAG``: run summary (Rea's table rows) and PNG figures from a recorded bag."""
    from ps_guidance.recording.bag_report import format_report, report_bag

    try:
        result = report_bag(args.problem, out=None if args.out == "report" else args.out,
                            plots=not args.no_plots)
    except FileNotFoundError as exc:
        print(f"error: {exc}")
        return 2
    print(json.dumps(result) if args.json else format_report(result))
    return 0
