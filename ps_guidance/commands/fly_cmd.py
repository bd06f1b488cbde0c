"""``ps-guidance fly NAME [--json] [--seed N] ...``: an offline flight, launch or Yan (2006).

Yan's scenarios (``pendulum-*``, ``npsat1-slew``, ``magnetic-case1/2``) are flown by
:mod:`ps_guidance.commands.yan_cmd` (their JSON carries each scenario's own figures; ``--samples``);
the launch cases below by :mod:`ps_guidance.flight`. ``fly --help`` lists every name.

Launch: CASE is ``rea-I``, ``rea-II`` (open loop), ``rea-III``, ``rea-IV`` (Rea's closed loop: 20 nodes, 50 s
cycle, 10 iterations), ``ours-III``, ``ours-IV`` (converged re-solves every 1 s with near-term node
concentration), ``ours-III-coast``, ``ours-IV-coast`` (the same engine on burn – Kepler coast – burn guidance
NLPs), or their ``-dispersed`` variants (``--seed`` draws the dispersions; a seed on a nominal case disperses
it as well). Prints Rea's Table 8.2–8.5 layout; ``--json`` prints one
object instead (keys: the fields of :class:`ps_guidance.flight.report.FlightReport`, among them
final_altitude_km, final_speed_km_s, eccentricity, inclination_deg, final_mass_fraction,
trim_mass_fraction, final_time_s, max_q_pa, max_sensed_accel_g, cycles, solve_time_median_s,
solve_time_p99_s, deadline_misses, status_counts). Progress goes to stderr.
``--reference`` also solves the converged open-loop optima of the truth model (flight/reference.py): the
best trajectory with the flight's own t_f (``basin_optimum``; adds ``reference_mass_fraction`` and
``mass_fraction_vs_reference_pct``) and the best one at any t_f (``long_coast_optimum``; adds
``best_mass_fraction``, ``best_final_time_s`` and ``mass_fraction_vs_best_pct``). Launch cases only. A
dispersed flight is judged on its own truth model (its thrust, Isp and density scales and its wind;
``reference_has_wind``), not on its initial-state and navigation errors.
"""
from __future__ import annotations

import json
import sys


# ps_guidance.flight.cases CASES + DISPERSED, spelled out so `--help` needs no numerics (a test keeps them equal)
LAUNCH_CASES = {
    "rea-I": "Rea Case I: open loop, simplified aero in the truth",
    "rea-II": "Rea Case II: open loop, tabular aero in the truth",
    "rea-III": "Rea Case III: 20 nodes, 50-s cycle, 10 iterations, simplified aero",
    "rea-IV": "Rea Case IV: as III with tabular aero in the truth",
    "ours-III": "ours: converged re-solves every 1 s, near-term node concentration, simplified aero",
    "ours-IV": "ours on Case IV's mismatch (tabular aero in the truth)",
    "ours-III-dispersed": "ours-III with dispersions drawn by --seed",
    "ours-IV-dispersed": "ours-IV with dispersions drawn by --seed",
    "ours-III-coast": "ours, burn - Kepler coast - burn guidance (the optimum's structure), simplified aero",
    "ours-IV-coast": "ours-III-coast on Case IV's mismatch (tabular aero in the truth)",
    "ours-III-coast-dispersed": "ours-III-coast with dispersions drawn by --seed",
    "ours-IV-coast-dispersed": "ours-IV-coast with dispersions drawn by --seed",
}


def flight_names() -> dict[str, str]:
    """Every name ``fly`` accepts, with a one-line description (launch cases first, then Yan's)."""
    from ps_guidance.commands.yan_cmd import DESCRIPTIONS

    return {**LAUNCH_CASES, **DESCRIPTIONS}


def register(subparsers) -> None:
    import argparse

    from ps_guidance.commands.yan_cmd import add_yan_options

    listing = "\n".join(f"  {name:<36} {text}" for name, text in flight_names().items())
    fly = subparsers.add_parser("fly", help="offline closed-/open-loop flight: Rea's Cases I-IV and ours, Yan's "
                                            "pendulum, NPSAT1 slew and magnetic law",
                                description="Fly one named scenario offline and print its figures.",
                                epilog="names:\n" + listing, formatter_class=argparse.RawDescriptionHelpFormatter)
    fly.add_argument("case", metavar="NAME", help="scenario name (listed below)")
    fly.add_argument("--json", action="store_true", help="print one JSON object")
    fly.add_argument("--seed", type=int, default=None, help="dispersion seed (launch) / noise seed (pendulum)")
    add_yan_options(fly)
    fly.add_argument("--plot", metavar="FILE", default=None, help="plot altitude, speed, thrust, q, acceleration")
    fly.add_argument("--reference", action="store_true",
                     help="also solve the converged open-loop optimum of the truth model")
    fly.add_argument("--axial-prior", metavar="FILE", default=None,
                     help="burn-coast-burn cases: start the in-flight axial-force estimate from a previous flight's "
                          "(a fly --json output, its axial_estimate, or a JSON list of coefficients)")
    fly.add_argument("--derivatives", choices=("case", "compiled", "virtual-machine"), default="case",
                     help="launch cases: the guidance NLPs' derivatives as compiled C (same iterates, ~2x less CPU "
                          "per IPOPT iteration on ours-IV-coast; cached in $PS_GUIDANCE_CACHE or "
                          "~/.cache/ps_guidance, the first build compiles for ~2 min) or in CasADi's virtual machine; "
                          "default: the case's (ours-*-coast compiled, the others not)")
    fly.set_defaults(func=run_fly)


def run_fly(args) -> int:
    from ps_guidance.commands import yan_cmd

    if args.case in yan_cmd.NAMES:
        return yan_cmd.run_yan(args.case, args.json, args.seed, args.samples)
    if args.samples is not None:
        print("--samples applies to Yan's npsat1-slew and magnetic-case* only", file=sys.stderr)
        return 2
    if args.case not in LAUNCH_CASES:
        print(f"unknown flight {args.case!r}; known: {', '.join(flight_names())}", file=sys.stderr)
        return 2
    from ps_guidance.flight import case_named, fly, format_table, report_of
    from ps_guidance.flight.reference import basin_optimum, has_wind, long_coast_optimum, model_of

    try:
        case = case_named(args.case, args.seed)
    except KeyError as exc:
        print(exc.args[0], file=sys.stderr)
        return 2
    if args.derivatives != "case":
        from ps_guidance.flight.cases import with_derivatives
        try:
            case = with_derivatives(case, args.derivatives)
        except ValueError as exc:
            print(f"--derivatives: {exc}", file=sys.stderr)
            return 2
    if args.axial_prior is not None:
        try:
            case = with_axial_prior(case, args.axial_prior)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            print(f"--axial-prior {args.axial_prior}: {exc}", file=sys.stderr)
            return 2
    print(f"flying {case.name}: {case.description}", file=sys.stderr, flush=True)
    result = fly(case, progress=True)
    report = report_of(result)
    reference = best = None
    if args.reference:
        model = model_of(case.dispersions)      # a dispersed flight is judged on its own truth model, wind too
        reference = basin_optimum(case.truth_aero, report.final_time_s, model=model).mass_fraction
        best = long_coast_optimum(case.truth_aero, model=model)
    if args.plot:
        plot_flight(result, args.plot)
    if args.json:
        record = report.to_json()
        estimator = getattr(result.engine, "axial_estimator", None)
        if estimator is not None:
            record["axial_estimate"] = estimator.to_json()
        if reference is not None:
            record["reference_mass_fraction"] = reference
            record["reference_has_wind"] = has_wind(model)
            record["mass_fraction_vs_reference_pct"] = 100.0 * (report.final_mass_fraction / reference - 1.0)
            record["best_mass_fraction"] = best.mass_fraction
            record["best_final_time_s"] = best.final_time_s
            record["mass_fraction_vs_best_pct"] = 100.0 * (report.final_mass_fraction / best.mass_fraction - 1.0)
        if args.plot:
            record["plot"] = args.plot
        print(json.dumps(record))
    else:
        print(format_table(report, reference))
        if best is not None:
            print(f"mass fraction vs the best open-loop optimum ({best.mass_fraction:.6f} at t_f "
                  f"{best.final_time_s:.0f} s): {100 * (report.final_mass_fraction / best.mass_fraction - 1):+.3f} %")
    return 0


def with_axial_prior(case, path: str):
    """``case`` whose engine starts its axial-force estimate from the coefficients in ``path``: a ``fly --json``
    output (its ``axial_estimate.corrections``), an ``axial_estimate`` object, or a plain list."""
    from dataclasses import replace

    from ps_guidance.realtime.ascent_guidance import AXIAL_BASIS

    with open(path) as f:
        data = json.load(f)
    if isinstance(data, dict):
        data = data.get("axial_estimate", data)["corrections"]
    corrections = tuple(float(c) for c in data)
    if len(corrections) != AXIAL_BASIS.size:
        raise ValueError(f"{len(corrections)} coefficients, the Mach basis has {AXIAL_BASIS.size}")
    if not case.engine.estimate_axial_force or not getattr(case.guidance, "axial_correction", False):
        raise ValueError(f"{case.name} flies no axial-force estimate (burn-coast-burn cases only)")
    return replace(case, engine=replace(case.engine, axial_prior=corrections))


def plot_flight(result, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    planet = result.mission.vehicle.planet
    t = result.times
    fig, axes = plt.subplots(5, 1, figsize=(8, 12), sharex=True)
    axes[0].plot(t, (np.linalg.norm(result.states[:, :3], axis=1) - planet.radius) / 1e3)
    axes[0].set_ylabel("altitude [km]")
    axes[1].plot(t, np.linalg.norm(result.states[:, 3:6], axis=1))
    axes[1].set_ylabel("|V| [m/s]")
    axes[2].plot(t, result.thrust / 1e6)
    axes[2].set_ylabel("thrust [MN]")
    axes[3].plot(t, result.dynamic_pressure / 1e3)
    axes[3].axhline(15.0, color="r", lw=0.8)
    axes[3].set_ylabel("q [kPa]")
    axes[4].plot(t, result.sensed_acceleration_g)
    axes[4].axhline(4.0, color="r", lw=0.8)
    axes[4].set_ylabel("|a_sensed| [g]")
    axes[4].set_xlabel("t [s]")
    axes[0].set_title(result.case.description, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
