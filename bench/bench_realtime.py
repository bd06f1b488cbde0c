"""Real-time guidance bench: per-cycle re-solve times of the 3-D ascent in closed-loop flight, Rea's Cases
I-IV next to ours, and a dispersed sweep.

    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py cases            # rea-I..IV, ours-III, ours-IV
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py cases --cases ours-III-coast ours-IV-coast --clock thread_cpu
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py dispersed --runs 20 [--base ours-IV-coast-dispersed]
        [--air-data on|off|both] [--axial on|off|both] [--hessian-shift on|off|both] [--refinement on|off|both]
        [--thrust-direction on|off|both]
        [--jobs 2] [--clock thread_cpu]
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py period --periods 1 0.5 0.25 [--period-case ours-IV-coast]
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py resolve --points 20 30 40 --repeat 7
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py speed    # ms per iteration, and the --budget-scale
        that emulates the machine the timing targets were met on (then: cases/dispersed --budget-scale K)
    OPENBLAS_NUM_THREADS=1 python bench/bench_realtime.py overhead --period-case ours-IV-coast --seconds 120
        # where a re-plan's thread CPU goes: estimates, delay prediction, set-up, IPOPT, extraction, plan build

Prints for every flight the thesis-format figures, max q / acceleration between nodes, solve-time median
and p99 (wall and CPU), deadline misses (re-solves whose wall time exceeded the budget = the compensated
latency), and the machine load (the machine is shared: wall time can exceed CPU time).

``resolve`` (issue 4 item 2): the 3-D single-stage problem of Table 8.1 in the form guidance re-solves it
(D, not D²: the D² Hessian is dense, docs/rea_problems.md; roll pinned; the coast-attitude regulariser;
node-1 controls free; one phase of N points), cold and warm at each N, side by side with ratios:

* cold — one cold IPOPT solve (mu_init 0.1) from the converged plan's primal values (as bench_rea ``timing``);
* warm — re-solve after perturbing the lift-off state (σ 10 m per axis, 0.5 m/s per axis) from the converged
  plan's primal and dual vectors, tol 1e-8, **fully converged** (IPOPT Solve_Succeeded; the count is printed);
* warm, real-time early exit (tol 1e-6, acceptable 1e-4, as flown);
* warm, capped at 10 iterations (Rea Cases III/IV's setting: 74 s of CPU per re-solve in 2001).
"""
from __future__ import annotations

import argparse
import json
import os
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: one BLAS thread (timings are per core)
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from ps_guidance.flight import case_named, fly, format_table, report_of  # noqa: E402
from ps_guidance.flight.cases import with_compiled_derivatives, with_derivatives  # noqa: E402
from ps_guidance.flight.reference import (NOMINAL_MODEL, basin_optimum, converged_optimum,  # noqa: E402
                                          has_wind, long_coast_optimum, model_of)

REA_CPU_PER_RESOLVE_S = 74.0      # Rea (2001) Ch. 8: CPU per 10-iteration re-optimisation (74-93 s)
# The machine the real-time targets were met on (sessions 3-7): 5.5 ms per IPOPT iteration of the
# ours-IV-coast re-solves over the first 30 s, measured without the axial-force parameters; they cost +16 %
# per iteration (session 9). Derived, not measured on one run: the ``speed`` verb's reference.
REFERENCE_MS_PER_ITERATION = 5.5 * 1.16


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} / {five:.2f} / {fifteen:.2f} on {os.cpu_count()} CPUs"


def targets(report, reference, clock: str = "wall", budget_scale: float = 1.0) -> dict:
    """The issue's targets; ``reference`` = the mass yardstick (see :func:`yardsticks`). ``clock``: the
    re-plan times judged are wall (``"wall"``) or CPU (``"thread_cpu"``: the deadline clock of the run).
    With a ``budget_scale`` (see :func:`with_clock`) the times are divided by it and the keys say so: the
    emulated machine's times, not measured ones."""
    median = (report.replan_cpu_median_s if clock == "thread_cpu" else report.replan_wall_median_s) / budget_scale
    p99 = (report.replan_cpu_p99_s if clock == "thread_cpu" else report.replan_wall_p99_s) / budget_scale
    emulated = "" if budget_scale == 1.0 else f" (times / {budget_scale:g}, emulated)"
    return {
        "|dh| < 100 m": abs(report.altitude_error_m) < 100.0,
        "|dv| < 0.5 m/s": abs(report.speed_error_m_s) < 0.5,
        "e < 1e-4": report.eccentricity < 1e-4,
        "|di| < 0.001 deg": abs(report.inclination_error_deg) < 1e-3,
        "mass within 0.5 % of optimum": abs(report.final_mass_fraction / reference - 1.0) < 5e-3,
        "max q <= 1.01 q_max": report.max_q_pa <= 1.01 * 15_000.0,
        "p99 <= 200 ms" + emulated: p99 <= 0.2,
        "median <= 50 ms" + emulated: median <= 0.05,
        "no deadline misses": report.deadline_misses == 0,
    }


def yardsticks(aero: str, report, model: tuple = NOMINAL_MODEL) -> dict:
    """Mass against the open-loop optimum of the basin flown (the yardstick of the targets) and against the
    best optimum known (short- and long-coast basins; flight/reference.py), both on the truth ``model`` (a
    dispersed flight's thrust, Isp and density scales and its wind: :func:`model_of`). With a wind, also
    against the still-air optimum of the same scales (``vs_still_air_basin_pct``: the yardstick of sessions
    7-12, for comparison)."""
    basin = basin_optimum(aero, report.final_time_s, model=model)
    best = max(converged_optimum(aero, model=model), long_coast_optimum(aero, model=model),
               key=lambda o: o.mass_fraction)
    marks = {"basin": basin.basin, "basin_optimum": basin.mass_fraction, "basin_tf_s": basin.final_time_s,
             "vs_basin_pct": 100 * (report.final_mass_fraction / basin.mass_fraction - 1),
             "best_optimum": best.mass_fraction, "best_tf_s": best.final_time_s, "model": list(model[:3]),
             "wind": has_wind(model), "vs_best_pct": 100 * (report.final_mass_fraction / best.mass_fraction - 1)}
    if has_wind(model):
        still = basin_optimum(aero, report.final_time_s, model=model[:3])
        marks.update({"still_air_basin_optimum": still.mass_fraction,
                      "vs_still_air_basin_pct": 100 * (report.final_mass_fraction / still.mass_fraction - 1)})
    return marks


def with_clock(case, clock: str, budget_scale: float = 1.0):
    """``case`` with its engine's deadline measured on ``clock`` ("wall" or "thread_cpu"; see EngineConfig),
    and its re-plan budget times ``budget_scale`` ("untimed" clock: no budget at all, as Rea's optimizer).

    Why a scale: the offline simulator flies each plan from t_k + latency whatever the compute took, so the
    budget only decides where re-solves are cut. Scaled by this machine's measured slowdown per IPOPT
    iteration (``speed`` prints it), the cuts are those of a machine that much faster: the same iterations
    fit in the budget. The latency, and so the flown timeline, is unchanged."""
    if clock == "untimed":
        return replace(case, wall_budget_s=None)
    if budget_scale <= 0.0:
        raise ValueError(f"budget_scale must be positive, not {budget_scale}")
    budget = None if case.wall_budget_s is None else case.wall_budget_s * budget_scale
    return replace(case, wall_budget_s=budget, engine=replace(case.engine, deadline_clock=clock))


def without_air_data(case):
    """``case`` on a vehicle without air data (guidance plans with the standard air throughout)."""
    return replace(case, air_data=None, engine=replace(case.engine, estimate_air_density=False))


def without_axial_estimate(case):
    """``case`` with guidance flying its own axial force coefficient throughout (no in-flight C_A(M) estimate)."""
    return replace(case, engine=replace(case.engine, estimate_axial_force=False))


def without_planned_thrust_scale(case):
    """``case`` (a burn–coast–burn one) with its NLPs planning the nominal thrust (the engine's predictions still
    fly the estimate): ``AscentCoastGuidanceConfig.plan_thrust_scale`` off."""
    if not hasattr(case.guidance, "plan_thrust_scale"):
        raise ValueError(f"{case.name}: only the burn-coast-burn guidance plans with the thrust estimate")
    return replace(case, guidance=replace(case.guidance, plan_thrust_scale=False))


def with_continuation(case, tol: float = 0.1):
    """``case`` whose re-solve after a timed-out one starts from that one's iterate (``EngineConfig.
    continuation_violation_tol``) instead of the last good plan."""
    return replace(case, engine=replace(case.engine, continuation_violation_tol=tol))


def with_hessian_shift(case):
    """``case`` (a burn–coast–burn one) whose boost re-solves step with the attitude Hessian shift of session 22
    (``AscentCoastGuidanceConfig.attitude_hessian_shift`` = :data:`~ps_guidance.flight.cases.ATTITUDE_HESSIAN_SHIFT`)."""
    from ps_guidance.flight.cases import ATTITUDE_HESSIAN_SHIFT
    if not hasattr(case.guidance, "attitude_hessian_shift"):
        raise ValueError(f"{case.name}: only the burn-coast-burn guidance has the attitude Hessian shift")
    return replace(case, guidance=replace(case.guidance, attitude_hessian_shift=ATTITUDE_HESSIAN_SHIFT))


def with_thrust_direction(case):
    """``case`` (a burn–coast–burn one) whose NLPs fly the thrust direction u instead of the quaternion
    (``AscentCoastGuidanceConfig.attitude = "thrust-direction"``; the commands are the same quaternions)."""
    if not hasattr(case.guidance, "attitude"):
        raise ValueError(f"{case.name}: only the burn-coast-burn guidance has the attitude choice")
    return replace(case, guidance=replace(case.guidance, attitude="thrust-direction"))


def without_minimum_refinement(case):
    """``case`` (a burn–coast–burn one) whose warm IPOPT instances skip the linear solve's minimum iterative
    refinement step (``min_refinement_steps 0``; IPOPT still refines when the residual asks for it)."""
    if not hasattr(case.guidance, "warm_ipopt"):
        raise ValueError(f"{case.name}: only the burn-coast-burn guidance has warm_ipopt")
    return replace(case, guidance=replace(case.guidance,
                                          warm_ipopt=tuple(case.guidance.warm_ipopt) + (("min_refinement_steps", 0),)))


VARIANTS = {"with air data": lambda case: case, "without": without_air_data,
            "with axial estimate": lambda case: case, "without axial estimate": without_axial_estimate,
            "thrust estimate planned": lambda case: case, "nominal thrust planned": without_planned_thrust_scale,
            "restart from the last plan": lambda case: case, "timed-out iterate continued": with_continuation,
            "compiled derivatives": with_compiled_derivatives,
            "virtual machine": lambda case: with_derivatives(case, "virtual-machine"),
            "exact Hessian": lambda case: case, "attitude Hessian shift": with_hessian_shift,
            "one refinement step": lambda case: case, "no minimum refinement": without_minimum_refinement,
            "quaternion attitude": lambda case: case, "thrust-direction attitude": with_thrust_direction}
"""The dispersed sweep's variants: name -> how the case is changed (the first of each pair is the shipped one)."""


def _fly_report(args):
    """One dispersed flight and then its yardstick, in the same (worker) process. Why the yardstick here: solved
    in the parent while the workers fly, it made a ``--jobs 2`` sweep three busy processes on two cores, and the
    flights' thread-CPU timings counted that contention (session 20)."""
    name, seed, clock, variant, budget_scale = args
    case = VARIANTS[variant](with_clock(case_named(name, seed), clock, budget_scale))
    result = fly(case)
    report = report_of(result)
    aero = "tabular" if "IV" in name else "simplified"
    mark = yardsticks(aero, report, model_of(case_named(name, seed).dispersions))
    return report, result.engine.problem.air_density_scale, case.air_data is not None, mark


def dispersed(base: str, seeds: list[int], clock: str, jobs: int, variants: tuple[str, ...],
              budget_scale: float = 1.0) -> dict:
    """Fly ``base`` dispersed for every seed (and variant, :data:`VARIANTS`: with / without air data, with /
    without the axial-force estimate); per-flight JSON lines as they land, then per variant the medians, worst
    cases and targets met, and with two variants the paired per-seed differences (same seed = same truth, winds
    and navigation noise)."""
    flights = [(base, seed, clock, variant, budget_scale) for seed in seeds for variant in variants]
    pool = None
    if jobs > 1:
        import multiprocessing
        pool = multiprocessing.get_context("fork").Pool(jobs)
    flown = pool.imap(_fly_report, flights) if pool is not None else map(_fly_report, flights)
    results: dict[str, list] = {v: [] for v in variants}
    try:
        for (_, seed, _, variant, _), (report, estimate, air, mark) in zip(flights, flown):   # printed as each lands
            truth = case_named(base, seed).dispersions
            met = targets(report, mark["basin_optimum"], clock, budget_scale)
            results[variant].append((seed, report, mark, met, estimate, truth.density_scale, air))
            print(json.dumps({"seed": seed, "variant": variant, "truth_density_scale": truth.density_scale,
                              "estimated_density_scale": estimate, **report.to_json(), "yardsticks": mark,
                              "targets": met}), flush=True)
    finally:                                                # the workers end with the sweep, also on errors
        if pool is not None:
            pool.terminate()
            pool.join()
    for variant, rows in results.items():
        reports, marks, table = [r[1] for r in rows], [r[2] for r in rows], [r[3] for r in rows]
        print(f"## {base}, {len(rows)} seeds, {variant} (deadline clock {clock})")
        for key in ("altitude_error_m", "speed_error_m_s", "eccentricity", "inclination_error_deg",
                    "final_mass_fraction", "final_time_s", "max_q_pa", "max_sensed_accel_g",
                    "solve_time_median_s", "solve_time_p99_s", "replan_wall_median_s", "replan_wall_p99_s",
                    "replan_cpu_median_s", "replan_cpu_p99_s",
                    "deadline_misses", "near_feasible_plans"):
            values = np.array([getattr(r, key) for r in reports])
            worst = values[np.argmax(np.abs(values))] if key != "final_mass_fraction" else values.min()
            print(f"{key:24s} median {np.median(values):.6g}  worst {worst:.6g}")
        for key in ("vs_basin_pct", "vs_best_pct", "vs_still_air_basin_pct"):
            if not all(key in m for m in marks):
                continue
            values = np.array([m[key] for m in marks])
            print(f"mass {key:12s} median {np.median(values):+.3f} %  worst {values.min():+.3f} %")
        errors = np.array([100 * (r[4] / r[5] - 1) for r in rows])
        if all(r[6] for r in rows):
            print(f"air estimate vs truth    median {np.median(errors):+.2f} %  worst {errors[np.argmax(abs(errors))]:+.2f} %")
        for key in table[0]:
            print(f"target {key:30s} met in {sum(t[key] for t in table)} / {len(table)} runs")
        print(f"runs meeting every target: {sum(all(t.values()) for t in table)} / {len(table)}")
    if len(variants) == 2:
        with_air, without = results[variants[0]], results[variants[1]]
        print(f"## paired: {variants[0]} minus {variants[1]}, per seed")
        print(f"{'seed':>4s} {'density':>8s} {'estimate':>8s} {'mass vs opt. (first / second) %':>32s} "
              f"{'max q (first / second) kPa':>28s} {'misses':>8s}")
        gains, q_drops = [], []
        for a, b in zip(with_air, without):
            gains.append(a[2]["vs_basin_pct"] - b[2]["vs_basin_pct"])
            q_drops.append(a[1].max_q_pa - b[1].max_q_pa)
            print(f"{a[0]:4d} {a[5]:8.4f} {a[4]:8.4f} {a[2]['vs_basin_pct']:+13.3f} / {b[2]['vs_basin_pct']:+.3f} "
                  f"{a[1].max_q_pa / 1e3:14.2f} / {b[1].max_q_pa / 1e3:.2f} "
                  f"{a[1].deadline_misses:5d} / {b[1].deadline_misses}")
        print(f"mass gain, {variants[0]}: median {np.median(gains):+.3f} points, mean {np.mean(gains):+.3f}, "
              f"worst {min(gains):+.3f}, best {max(gains):+.3f}")
        print(f"max q change: median {np.median(q_drops):+.0f} Pa; "
              f"q <= 1.01 q_max {variants[0]} {sum(a[3]['max q <= 1.01 q_max'] for a in with_air)} / {len(with_air)}, "
              f"{variants[1]} {sum(b[3]['max q <= 1.01 q_max'] for b in without)} / {len(without)}")
    return results



def speed(seconds: float = 30.0, compiled: bool = False) -> float:
    """ms per IPOPT iteration (IPOPT wall time over iterations) of the untimed ours-IV-coast re-solves over the
    first ``seconds``, and the budget scale that emulates the reference machine on this one. The reference was
    measured with CasADi's virtual machine, so the scale comes from that flight; ``compiled`` also flies the same
    seconds with compiled derivatives (identical iterates) and prints both figures and their ratio."""
    def flown(case):
        records = [r for r in fly(case, stop_time=seconds).engine.records if r.solved][1:]   # [0]: pre-flight
        iterations = np.array([r.iterations for r in records])
        times = np.array([r.solve_time_s for r in records])
        return records, iterations, times, 1e3 * times.sum() / iterations.sum()

    case = with_derivatives(with_clock(case_named("ours-IV-coast"), "untimed"), "virtual-machine")
    records, iterations, times, ms = flown(case)
    print(f"speed: {len(records)} re-solves, median {np.median(iterations):.0f} it, {1e3 * np.median(times):.1f} ms; "
          f"{ms:.2f} ms per iteration; reference {REFERENCE_MS_PER_ITERATION:.2f} ms: --budget-scale "
          f"{ms / REFERENCE_MS_PER_ITERATION:.2f} ({load()})", flush=True)
    if compiled:
        _, c_iterations, c_times, c_ms = flown(with_compiled_derivatives(case))
        same = "identical" if np.array_equal(c_iterations, iterations) else "DIFFERENT"
        print(f"speed, compiled derivatives: median {np.median(c_iterations):.0f} it ({same} iteration counts), "
              f"{1e3 * np.median(c_times):.1f} ms; {c_ms:.2f} ms per iteration; virtual machine / compiled: "
              f"{ms / c_ms:.2f} per iteration, {np.median(times) / np.median(c_times):.2f} median re-solve "
              f"({load()})", flush=True)
    return ms


# (label, module path, class, method) of the re-plan's parts timed by ``overhead``; nested parts (extraction and
# the slack lift inside the solve, the drag model inside configure) are printed indented under their parent
OVERHEAD_PARTS = (
    ("air-data estimate", "ps_guidance.realtime.engine", "GuidanceEngine", "_update_air_estimate"),
    ("axial-force estimate", "ps_guidance.realtime.engine", "GuidanceEngine", "_update_axial_estimate"),
    ("thrust estimate (q-gated)", "ps_guidance.realtime.engine", "GuidanceEngine", "_update_thrust_estimate"),
    ("delay prediction", "ps_guidance.realtime.engine", "GuidanceEngine", "_predict"),
    ("configure (bounds, parameters)", "ps_guidance.realtime.ascent_coast_guidance", "AscentCoastGuidanceProblem",
     "configure"),
    ("  of it: drag-loss model", "ps_guidance.realtime.ascent_coast_guidance", "AscentCoastGuidanceProblem",
     "_drag_model_at"),
    ("shifted warm start", "ps_guidance.realtime.ascent_coast_guidance", "AscentCoastGuidanceProblem", "warm_guess"),
    ("configure (bounds, parameters)", "ps_guidance.realtime.ascent_guidance", "AscentGuidanceProblem", "configure"),
    ("shifted warm start", "ps_guidance.realtime.ascent_guidance", "AscentGuidanceProblem", "warm_guess"),
    ("solve (IPOPT and around it)", "ps_guidance.solve.solver", "Solver", "solve"),
    ("  of it: slack lift", "ps_guidance.solve.solver", "Solver", "_lift_slacks"),
    ("  of it: solution extraction", "ps_guidance.solve.solver", "Solver", "_extract"),
    ("plan build (interpolants, coasts)", "ps_guidance.realtime.engine", "GuidanceEngine", "_make_plan"),
    ("after the plan is published (deferred axial sample)", "ps_guidance.realtime.engine", "GuidanceEngine",
     "_run_deferred_axial_estimate"),
)


def overhead(case_name: str, seconds: float) -> dict:
    """Thread CPU of each part of the re-plan (:data:`OVERHEAD_PARTS`) over the re-solves of the first ``seconds``
    of an untimed flight (deterministic: the same iterates every run), medians and means per re-solve, and what
    is left outside the solve. Each part is wrapped with a timer for this run only."""
    import importlib
    import time

    from ps_guidance.realtime.engine import GuidanceEngine
    spent: dict[str, float] = {}
    active = [False]
    originals = []

    def timed(label, method):
        def wrapper(*args, **kwargs):
            if not active[0]:
                return method(*args, **kwargs)
            started = time.thread_time()
            try:
                return method(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0.0) + time.thread_time() - started
        return wrapper

    for label, module, cls, name in OVERHEAD_PARTS:
        owner = getattr(importlib.import_module(module), cls)
        originals.append((owner, name, getattr(owner, name)))
        setattr(owner, name, timed(label, getattr(owner, name)))
    rows = []
    replan = GuidanceEngine.replan

    def timed_replan(self, *args, **kwargs):
        spent.clear()
        active[0] = True
        started = time.thread_time()
        try:
            return replan(self, *args, **kwargs)
        finally:
            active[0] = False
            if "solve (IPOPT and around it)" in spent:       # re-solves only (not holds, not the terminal phase)
                rows.append(dict(spent, total=time.thread_time() - started))
    GuidanceEngine.replan = timed_replan
    try:
        fly(with_clock(case_named(case_name), "untimed"), stop_time=seconds)
    finally:
        GuidanceEngine.replan = replan
        for owner, name, method in originals:
            setattr(owner, name, method)
    rows = rows[1:]                                           # [0]: the first re-plan after the pre-flight solve
    table = {}
    print(f"overhead: {case_name}, {len(rows)} re-solves in the first {seconds:g} s (untimed), thread CPU ({load()})")
    print("| part | median [ms] | mean [ms] | share of the mean re-plan |")
    print("|---|---|---|---|")
    total_mean = float(np.mean([r["total"] for r in rows]))
    for label in list(dict.fromkeys(p[0] for p in OVERHEAD_PARTS)) + ["total"]:
        values = 1e3 * np.array([r.get(label, 0.0) for r in rows])
        table[label] = {"median_ms": float(np.median(values)), "mean_ms": float(values.mean())}
        print(f"| {label} | {np.median(values):.2f} | {values.mean():.2f} | "
              f"{values.mean() / (1e3 * total_mean):.0%} |")
    deferred = "after the plan is published (deferred axial sample)"
    published = 1e3 * np.array([r["total"] - r.get(deferred, 0.0) for r in rows])
    outside = 1e3 * np.array([r["total"] - r.get(deferred, 0.0) - r["solve (IPOPT and around it)"] for r in rows])
    for label, values in (("until the plan is published", published),
                          ("of it outside the solve", outside)):
        table[label] = {"median_ms": float(np.median(values)), "mean_ms": float(values.mean())}
        print(f"| {label} | {np.median(values):.2f} | {values.mean():.2f} | "
              f"{values.mean() / (1e3 * total_mean):.0%} |", flush=True)
    return table


def run_cases(names, with_reference=True, clock="wall", budget_scale=1.0):
    out = []
    for name in names:
        print(f"# {name} ({load()}, deadline clock {clock}, budget x {budget_scale:g})", flush=True)
        report = report_of(fly(with_clock(case_named(name), clock, budget_scale), progress=True))
        marks = yardsticks(case_named(name).truth_aero, report) if with_reference else None
        reference = marks["basin_optimum"] if marks else None
        print(format_table(report, reference), flush=True)
        if marks is not None and name.startswith("ours"):
            print("mass yardsticks:", json.dumps(marks), flush=True)
            print("targets:", targets(report, reference, clock, budget_scale), flush=True)
        print(json.dumps(report.to_json()), flush=True)
        out.append(report)
    return out


def resolve(points=(20, 30, 40), repeat: int = 7) -> list[dict]:
    """Cold and warm re-solves of the Table 8.1 problem in guidance form (see the module docstring)."""
    import time

    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE as mission
    from ps_guidance.realtime.ascent_guidance import AscentGuidanceConfig, AscentGuidanceProblem
    from ps_guidance.realtime.types import MeasuredState
    from ps_guidance.models import launch_initial_state
    from ps_guidance.solve import SolveStatus, WarmStartOptions

    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)
    liftoff = MeasuredState(time=0.0, position=start.position, velocity=start.velocity,
                            mass=mission.vehicle.initial_mass)
    rows, preflight = [], None
    print(f"# resolve: Table 8.1, D, roll pinned, coast regulariser, node 1 free; {load()}", flush=True)
    for n in points:
        config = AscentGuidanceConfig(near_duration=None, far_points=n, fix_roll=True, coast_attitude_weight=1e-5,
                                      q_relaxation_weight=0.0, tf_rate_limit=None)
        variants = {
            "warm": WarmStartOptions(mu_init=1e-5, push=1e-6, tol=1e-8),
            "warm_rt": WarmStartOptions(mu_init=1e-5, push=1e-6, early_exit=True),
        }
        adapters = {k: AscentGuidanceProblem(mission, config, warm_options=w, preflight=preflight)
                    for k, w in variants.items()}
        adapter = adapters["warm"]
        adapter.configure(0.0, adapter.states_from_measurement(liftoff), None, first=True)
        plan = adapter.solver.solve(adapter.initial_guess(), warm=False, costates=False)
        if not plan.success:          # continue a stalled cold solve with the warm instance (as the engine)
            plan = adapter.solver.solve(plan, warm=True, costates=False)
        preflight = preflight or adapter._preflight
        rng = np.random.default_rng(1)
        perturbations = [(rng.normal(0.0, 10.0, 3), rng.normal(0.0, 0.5, 3)) for _ in range(repeat)]
        timings: dict[str, list] = {"cold": [], "warm": [], "warm_rt": [], "cap10": []}
        for dr, dv in perturbations:
            state = MeasuredState(time=0.0, position=start.position + dr, velocity=start.velocity + dv,
                                  mass=mission.vehicle.initial_mass)
            for name in ("cold", "warm", "warm_rt", "cap10"):
                a = adapters["warm_rt" if name == "warm_rt" else "warm"]
                a.configure(0.0, a.states_from_measurement(state), plan)
                cpu = time.process_time()
                if name == "cold":
                    sol = a.solver.solve(_primal_only(plan), warm=False, costates=False)
                else:
                    sol = a.solver.solve(plan, max_iter=10 if name == "cap10" else None, costates=False)
                timings[name].append((sol.solve_time_s, time.process_time() - cpu, sol.iterations, sol.status))
                a.solver.reset_bounds()
        row = {"nodes": n, "objective": plan.objective, "tf_s": plan.phases[-1].tf, "status": plan.status.value,
               "load": load()}
        for name, values in timings.items():
            walls = np.array([v[0] for v in values]); cpus = np.array([v[1] for v in values])
            row[f"{name}_ms"] = 1e3 * float(np.median(walls))
            row[f"{name}_cpu_ms"] = 1e3 * float(np.median(cpus))
            row[f"{name}_iterations"] = float(np.median([v[2] for v in values]))
            row[f"{name}_solved"] = sum(v[3] is SolveStatus.SOLVED for v in values)
            row[f"{name}_statuses"] = sorted({v[3].value for v in values})
        rows.append(row)
        print(f"N={n}: plan {row['status']} J={row['objective']:.6f} tf={row['tf_s']:.1f} s | "
              f"cold {row['cold_ms']:.0f} ms ({row['cold_iterations']:.0f} it) | "
              f"warm {row['warm_ms']:.1f} ms ({row['warm_iterations']:.0f} it, SOLVED {row['warm_solved']}/{repeat}) | "
              f"warm rt {row['warm_rt_ms']:.1f} ms ({row['warm_rt_iterations']:.0f} it {row['warm_rt_statuses']}) | "
              f"10-it cap {row['cap10_ms']:.1f} ms | CPU: cold {row['cold_cpu_ms']:.0f}, warm {row['warm_cpu_ms']:.1f}, "
              f"warm rt {row['warm_rt_cpu_ms']:.1f}, 10-it cap {row['cap10_cpu_ms']:.1f} ms | "
              f"cold/warm {row['cold_ms'] / row['warm_ms']:.1f}x | Rea 74 s CPU / ours 10-it CPU "
              f"{REA_CPU_PER_RESOLVE_S / (1e-3 * row['cap10_cpu_ms']):.0f}x | {row['load']}", flush=True)
    for clock, suffix in (("wall", "ms"), ("CPU", "cpu_ms")):
        print(f"{clock} time, medians of {repeat}:")
        print("| N | cold [ms] (it) | warm, converged [ms] (it, SOLVED) | warm early exit [ms] (it) | 10-it cap [ms] "
              "| cold/warm | Rea 74 s / 10-it cap |")
        for r in rows:
            print(f"| {r['nodes']} | {r['cold_' + suffix]:.0f} ({r['cold_iterations']:.0f}) | {r['warm_' + suffix]:.1f} "
                  f"({r['warm_iterations']:.0f}, {r['warm_solved']}/{repeat}) | {r['warm_rt_' + suffix]:.1f} "
                  f"({r['warm_rt_iterations']:.0f}) | {r['cap10_' + suffix]:.1f} | "
                  f"{r['cold_' + suffix] / r['warm_' + suffix]:.1f}x | "
                  f"{REA_CPU_PER_RESOLVE_S / (1e-3 * r['cap10_' + suffix]):.0f}x |")
    print(load())
    return rows


def _primal_only(solution):
    """The solution as a primal-only guess on its own mesh (what a cold start from a known trajectory gets)."""
    from ps_guidance.solve import Guess, PhaseGuess
    guess = solution.resample(solution.mesh)
    phases = {n: PhaseGuess(p.t0, p.tf, p.states, p.controls, None) for n, p in guess.phases.items()}
    return Guess(guess.mesh, phases, dict(solution.static_parameters), None)


# The paired-variant options of ``dispersed``: (flag, the variant "on" flies, the one "off" flies, which of them
# is shipped, help). "both" flies the shipped one first, then the other; a later option in this table overrides
# an earlier one.
PAIRED_OPTIONS = (
    ("--axial", "with axial estimate", "without axial estimate", "on",
     "dispersed: fly with the in-flight axial-force estimate (on, the default), without, or "
     "both (paired); with air data. Overrides --air-data"),
    ("--thrust-plan", "thrust estimate planned", "nominal thrust planned", "on",
     "dispersed, burn-coast-burn bases: the NLPs plan with the thrust estimate (on, the "
     "default), with the nominal thrust, or both (paired). Overrides --air-data and --axial"),
    ("--continuation", "timed-out iterate continued", "restart from the last plan", "off",
     "dispersed: after a timed-out re-solve, the next one starts from its iterate (on; "
     "EngineConfig.continuation_violation_tol 0.1), from the last good plan (off, the "
     "default), or both (paired). Overrides the other variant options"),
    ("--compiled", "compiled derivatives", "virtual machine", "on",
     "dispersed: the guidance NLPs' derivatives compiled to C (on; the ours-*-coast cases' "
     "default), in CasADi's virtual machine (off), or both (paired). Overrides the other "
     "variant options. speed (always measures the virtual machine, the reference's): 'on' "
     "or 'both' also flies the compiled derivatives, side by side"),
    ("--refinement", "one refinement step", "no minimum refinement", "on",
     "dispersed: the warm IPOPT instances with IPOPT's minimum of one iterative refinement "
     "step per linear solve (on, the default), without it (off: min_refinement_steps 0), or "
     "both (paired). Overrides the other variant options"),
    ("--hessian-shift", "attitude Hessian shift", "exact Hessian", "off",
     "dispersed: the boost re-solves step with the exact Hessian (off; the shipped "
     "setting), with session 22's attitude Hessian shift (on), or both (paired). "
     "Overrides the other variant options"),
    ("--thrust-direction", "thrust-direction attitude", "quaternion attitude", "off",
     "dispersed: the NLPs' attitude controls are the quaternion (off; the shipped setting), "
     "the thrust direction u with the roll from the launch plane (on), or both (paired). "
     "Overrides the other variant options"),
)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("what", choices=("cases", "dispersed", "period", "resolve", "speed", "overhead"))
    parser.add_argument("--seconds", type=float, default=120.0, help="overhead: flight time covered")
    parser.add_argument("--points", type=int, nargs="*", default=[20, 30, 40])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--cases", nargs="*", default=["rea-I", "rea-II", "rea-III", "rea-IV", "ours-III", "ours-IV"])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=0)
    parser.add_argument("--base", default="ours-IV-dispersed")
    parser.add_argument("--periods", type=float, nargs="*", default=[1.0, 0.5, 0.25])
    parser.add_argument("--period-case", default="ours-IV", help="period: the case whose cycle is swept")
    parser.add_argument("--clock", choices=("wall", "thread_cpu", "untimed"), default="wall",
                        help="deadline clock of the engine (thread_cpu emulates a dedicated core on a shared machine; "
                             "untimed: no re-plan budget, deterministic)")
    parser.add_argument("--budget-scale", type=float, default=1.0,
                        help="cases/dispersed/period: re-plan budget times this (the latency is unchanged): emulates a "
                             "machine this much faster per IPOPT iteration; measure it with the 'speed' verb")
    parser.add_argument("--jobs", type=int, default=1, help="dispersed: flights in parallel processes")
    parser.add_argument("--air-data", choices=("on", "off", "both"), default="on",
                        help="dispersed: fly with the vehicle's air data (guidance estimates the air), without, or "
                             "both (each seed twice, paired deltas printed)")
    for flag, _, _, _, text in PAIRED_OPTIONS:
        parser.add_argument(flag, choices=("on", "off", "both"), default=None, help=text)
    args = parser.parse_args()
    print(load(), "deadline clock", args.clock, "budget scale", args.budget_scale)
    if args.what == "speed":
        speed(compiled=args.compiled in ("on", "both"))
    elif args.what == "overhead":
        overhead(args.period_case, args.seconds)
    elif args.what == "cases":
        run_cases(args.cases, clock=args.clock, budget_scale=args.budget_scale)
    elif args.what == "resolve":
        resolve(tuple(args.points), args.repeat)
    elif args.what == "dispersed":
        seeds = list(range(args.seed0, args.seed0 + args.runs))
        variants = ("with air data", "without") if args.air_data == "both" else \
            (("with air data",) if args.air_data == "on" else ("without",))
        for flag, on, off, shipped, _ in PAIRED_OPTIONS:
            choice = getattr(args, flag[2:].replace("-", "_"))
            if choice is not None:
                both = (on, off) if shipped == "on" else (off, on)
                variants = {"both": both, "on": (on,), "off": (off,)}[choice]
        dispersed(args.base, seeds, args.clock, args.jobs, variants, args.budget_scale)
        print(load())
    else:
        for period in args.periods:
            case = case_named(args.period_case)
            budget = min(case.wall_budget_s, 0.4 * period)
            # the latency (the flown timeline) is the emulated machine's budget; only the cut is scaled
            case = replace(case, cycle_s=period, wall_budget_s=budget * args.budget_scale,
                           engine=replace(case.engine, latency_s=budget, deadline_clock=args.clock),
                           name=f"{args.period_case}@{period}s")
            report = report_of(fly(case))
            mark = yardsticks(case.truth_aero, report)
            print(f"period {period} s: " + json.dumps(report.to_json()), flush=True)
            print(f"period {period} s (budget {1e3 * budget:.0f} ms x {args.budget_scale:g}): mass "
                  f"{mark['vs_basin_pct']:+.3f} % vs {mark['basin_optimum']:.6f}; targets "
                  f"{targets(report, mark['basin_optimum'], args.clock, args.budget_scale)}", flush=True)
        print(load())
    return 0


if __name__ == "__main__":
    sys.exit(main())
