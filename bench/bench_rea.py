"""Benchmarks and studies for the Rea (2001) launch problems (not tests: heavy, timed, printed).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_rea.py [timing] [optima] [d2] [goddard] [--repeat 5]

* ``timing``  — 3-D single-stage guidance problem (Table 8.1) at 20/30/40 nodes in three variants
  (``TIMING_VARIANTS``: Rea's D² with pinned node-1 controls; D with roll fixed and node-1 controls free;
  the same with the real-time early exit): cold (one cold IPOPT solve from the converged primal) and warm
  (re-solve after a small perturbation of the lift-off state, primal + dual warm start through
  ``Solver.solve(previous)``), medians of ``--repeat`` runs, side by side with ratios; machine load printed.
* ``optima``  — Rea's single-phase problem at N = 20/30/40 (its optimum moves with N), then the converged
  table of the ``coast`` section.
* ``coast``   — Table 8.1 local optima in the burn–coast–burn formulation (``rea_ascent_single_stage_coast``):
  the mass fraction against the coast length (continuation), each basin continued in N to 4 significant
  digits, both aero models; patched-conic and coast-drag checks of the best; the distance of Rea's 0.042077.
* ``d2``      — 2-D launch, D vs D² in three coordinate systems at 20 and 40 nodes (cost, iterations, time).
* ``goddard`` — single-stage (both thrust variants) and the core's two-stage Goddard at increasing N.

Results are also written to bench/results_rea.json (merged per section).
"""
from __future__ import annotations

import json
import os
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: one BLAS thread (timings are per core)
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ps_guidance.problems.rea import ascent_single_stage as single                   # noqa: E402
from ps_guidance.problems.rea.guess import cold_start, make_mesh, primal_guess      # noqa: E402
from ps_guidance.problems.rea._nlp import build_solver                              # noqa: E402
from ps_guidance.transcription import TranscriptionOptions                          # noqa: E402

RESULTS = Path(__file__).with_name("results_rea.json")


def _load() -> str:
    with open("/proc/loadavg") as f:
        return f.read().split()[0:3].__str__()


def _save(section: str, data) -> None:
    merged = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    merged[section] = data
    RESULTS.write_text(json.dumps(merged, indent=1, default=float))


TIMING_VARIANTS = {
    # name: (D², fix_roll, release node-1 controls in re-solves, WarmStartOptions.real_time())
    "rea": (True, False, False, False),          # the thesis formulation as shipped before (D², pinned node 1)
    "d_roll": (False, True, True, False),        # D, roll fixed, node-1 controls free, tol 1e-8
    "d_roll_rt": (False, True, True, True),      # same, real-time early exit (tol 1e-6, acceptable 1e-4)
}


def timing(repeat: int = 5, variants=("rea", "d_roll", "d_roll_rt"), points=(20, 30, 40)) -> None:
    """Cold and warm solves of the Table 8.1 problem. The N = 20 plan comes from the bootstrap; N = 30/40
    are continued from it (a cold bootstrap straight at 30 lands in a poor point, docs). Warm = re-solve
    after perturbing the lift-off state (σ 10 m, 0.5 m/s) from the converged primal+dual."""
    from ps_guidance.solve import Solver, WarmStartOptions
    print(f"# 3-D single-stage (Table 8.1), load {_load()}, {os.cpu_count()} cpus")
    rows = []
    for variant in variants:
        d2, roll, release, real_time = TIMING_VARIANTS[variant]
        seed = cold_start(single, 20, second_order=d2, setup_kwargs={"fix_roll": roll})
        previous = seed.solution
        for n in points:
            rng = np.random.default_rng(1)
            t = time.perf_counter()
            problem = single.setup(fix_roll=roll)
            tp_solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=d2))
            solution = seed.solution if n == 20 else tp_solver.solve(primal_guess(previous, tp_solver.transcribed.mesh))
            prepare_s = time.perf_counter() - t
            solver = Solver(tp_solver.transcribed, None, WarmStartOptions.real_time() if real_time else WarmStartOptions())
            if n == 20:
                solver = Solver(seed.solver.transcribed, None,
                                WarmStartOptions.real_time() if real_time else WarmStartOptions())
            base = solution.phase().initial()
            cold_times, cold_iters = [], []
            for _ in range(repeat):
                sol = solver.solve(primal_guess(solution, solver.transcribed.mesh), warm=False, costates=False)
                cold_times.append(sol.solve_time_s); cold_iters.append(sol.iterations)
            warm_times, warm_iters, statuses = [], [], []
            for _ in range(repeat):
                solver.reset_bounds()
                perturbed = {k: base[k] + rng.normal(0.0, 10.0 if k[0] == "r" else 0.5) for k in base if k != "m"}
                solver.fix_initial_state("ascent", perturbed)
                if release:
                    solver.set_control_bounds("ascent", "T", 0.0, single.MISSION.vehicle.max_thrust, where="initial")
                    for c in ("qx", "qy", "qz", "qw"):
                        solver.set_control_bounds("ascent", c, -1.0, 1.0, where="initial")
                sol = solver.solve(solution, costates=False)
                warm_times.append(sol.solve_time_s); warm_iters.append(sol.iterations); statuses.append(sol.status.value)
            solver.reset_bounds()
            if solution.success:
                previous = solution
            row = dict(variant=variant, nodes=n, status=solution.status.value, objective=solution.objective,
                       tf=solution.phase().tf, prepare_s=prepare_s,
                       cold_ms=1e3 * statistics.median(cold_times), cold_iterations=statistics.median(cold_iters),
                       warm_ms=1e3 * statistics.median(warm_times), warm_iterations=statistics.median(warm_iters),
                       warm_max_iterations=max(warm_iters), warm_statuses=statuses,
                       ms_per_iteration=1e3 * sum(warm_times) / max(1, sum(warm_iters)), build_s=solver.build_time_s,
                       load=_load())
            row["cold_over_warm"] = row["cold_ms"] / row["warm_ms"]
            rows.append(row)
            print(f"{variant:10s} N={n}: {row['status']} J={row['objective']:.6f} tf={row['tf']:.1f}s | cold "
                  f"{row['cold_ms']:.0f} ms ({row['cold_iterations']:.0f} it) | warm {row['warm_ms']:.1f} ms "
                  f"({row['warm_iterations']:.0f} it, max {row['warm_max_iterations']}, {statuses}) | "
                  f"{row['ms_per_iteration']:.1f} ms/it | cold/warm {row['cold_over_warm']:.1f}x | load {row['load']}",
                  flush=True)
    print(f"# load after: {_load()}")
    _save("timing", {"load": _load(), "rows": rows})


REA_MASS_FRACTION = single.REFERENCE_VALUE       # Rea's 20-node prediction, 0.042077 at t_f = 956 s
FIGURE = Path(__file__).resolve().parents[1] / "docs" / "rea_table81_best.png"


def plot_burn_coast_burn(solution, single_phase, path: Path, title: str = "") -> None:
    """Altitude and thrust against time of a burn–coast–burn solution (LGL nodes, the Kepler coast sampled
    from its exact arc) next to Rea's single-phase 20-node plan; a small PNG for the docs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    radius = bcb.MISSION.vehicle.planet.radius
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True)
    for phase in solution.phases:
        r = np.sqrt(phase.states["rx"] ** 2 + phase.states["ry"] ** 2 + phase.states["rz"] ** 2)
        top.plot(phase.time, (r - radius) / 1e3, "o-", ms=2.5, lw=1.0, label=f"{phase.name} (LGL nodes)")
        bottom.plot(phase.time, phase.controls["T"] / 1e3, "o-", ms=2.5, lw=1.0, label=phase.name)
    t, rs, _ = bcb.coast_samples(solution)
    top.plot(t, (np.linalg.norm(rs, axis=1) - radius) / 1e3, "k-", lw=1.0, label="Kepler coast (exact arc)")
    bottom.plot([t[0], t[-1]], [0.0, 0.0], "k-", lw=1.0)
    ph = single_phase.phase()
    r = np.sqrt(ph.states["rx"] ** 2 + ph.states["ry"] ** 2 + ph.states["rz"] ** 2)
    top.plot(ph.time, (r - radius) / 1e3, "x:", color="grey", ms=3, lw=0.8, label="Rea's single phase, 20 nodes")
    bottom.plot(ph.time, ph.controls["T"] / 1e3, "x:", color="grey", ms=3, lw=0.8)
    top.set_ylabel("Altitude (km)")
    bottom.set_ylabel("Thrust (kN)")
    bottom.set_xlabel("Time (s)")
    for axis in (top, bottom):
        axis.grid(alpha=0.3)
    top.legend(fontsize=7)
    top.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path, dpi=80)
    plt.close(figure)

#: the basins of the Table 8.1 problem in the burn–coast–burn formulation: (label, held t_f or None = free)
COAST_BASINS = (("short: t_f held at Rea's 956 s", 956.0),
                ("intermediate: t_f held at 1400 s", 1400.0),
                ("half-orbit: t_f held at 2700 s", 2700.0),
                ("best: t_f and coast free", None))


def _vs_rea(value: float) -> float:
    """Rea's 0.042077 relative to ``value``, % (negative: Rea below it)."""
    return 100.0 * (REA_MASS_FRACTION / value - 1.0)


def coast_optima(aeros=("simplified", "tabular"), coast_step: float = 300.0, coast_max: float = 3300.0,
                 figure: Path | None = FIGURE) -> None:
    """Table 8.1 local optima in the burn–coast–burn formulation (rea_ascent_single_stage_coast), per aero model:
    (1) the single-phase 20-node bootstrap (Rea's problem) seeds a free burn–coast–burn solve; (2) a
    continuation over the coast length at 20/8/10 points maps m_f/m_o against the coast (the basins are its
    local maxima); (3) each basin — t_f held at Rea's 956 s, at 1400 s, at 2700 s, and the free optimum — is
    continued in N (``bcb.N_CONTINUATION``) until 4 significant digits stand; (4) the best is checked against
    a patched conic (impulsive insertion at apogee) and against the drag the Kepler coast neglects."""
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    print(f"# Table 8.1 basins, burn-coast-burn, load {_load()}, {os.cpu_count()} cpus", flush=True)
    out = {"load_start": _load(), "rea_mass_fraction": REA_MASS_FRACTION, "models": {}}
    for aero in aeros:
        t0 = time.process_time()
        seed = cold_start(single, 20, setup_kwargs={"aero": aero}).solution
        start = bcb.cold_start(None, plan=seed, setup_kwargs={"aero": aero}).solution
        print(f"## {aero}: single-phase 20 nodes {seed.status.value} m_f/m_o={seed.objective:.6f} "
              f"tf={seed.phase().tf:.1f} s -> burn-coast-burn 20/8/10 {start.status.value} "
              f"{start.objective:.6f} ({time.process_time() - t0:.1f} s CPU)", flush=True)
        problem, solver = bcb.build_solver(None, setup_kwargs={"aero": aero})
        c0 = bcb.phase_summary(start)["coast_s"]
        first = max(coast_step, coast_step * round(c0 / coast_step))
        grid_down = np.arange(first, coast_step - 1.0, -coast_step)
        grid_up = np.arange(first + coast_step, coast_max + 1.0, coast_step)
        curve = {}
        for grid in (grid_down, grid_up):
            for duration, sol in bcb.coast_continuation(solver, problem, start, grid, max_iter=800):
                curve[duration] = sol
        map_rows = []
        print(f"{'coast [s]':>9} {'status':10} {'m_f/m_o':>9} {'t_f [s]':>8} {'cut-off':>7} {'sweep':>6} {'it':>4}")
        for duration in sorted(curve):
            sol = curve[duration]
            d = bcb.phase_summary(sol)
            map_rows.append(dict(coast_s=duration, status=sol.status.value, mass_fraction=sol.objective,
                                 final_time_s=d["final_time_s"], cutoff_s=d["cutoff_s"],
                                 sweep_deg=d["coast_sweep_deg"], iterations=sol.iterations))
            print(f"{duration:9.0f} {sol.status.value:10} {sol.objective:9.6f} {d['final_time_s']:8.1f} "
                  f"{d['cutoff_s']:7.1f} {d['coast_sweep_deg']:6.1f} {sol.iterations:4d}", flush=True)
        ok = [c for c in sorted(curve) if curve[c].success]
        basin_rows, finest_held = [], []
        print(f"{'basin':34} {'mesh':44} {'status':10} {'m_f/m_o':>10} {'t_f [s]':>8} {'coast [s]':>9} "
              f"{'it':>4} {'CPU [s]':>7} {'Rea vs it':>9}")
        for label, held in COAST_BASINS:
            if held is None:   # free: from the best point of the map (warm, coast released) or the start
                bcb.fix_coast_duration(solver, None)
                best_point = max(ok, key=lambda c: curve[c].objective)
                released = solver.solve(curve[best_point], max_iter=1500)
                plan = released if released.success and released.objective > start.objective else start
            else:              # the map point whose t_f is nearest the held one
                plan = curve[min(ok, key=lambda c: abs(bcb.phase_summary(curve[c])["final_time_s"] - held))]
            runs = bcb.converge_in_n(plan, aero=aero, final_time_s=held)
            if held is None:
                # the free optimum is flat in t_f (several local optima within 1e-5): also release t_f from the
                # finest solution of each held basin, keep the best
                points, segments = bcb.N_CONTINUATION[-1]
                for other in finest_held:
                    released, cpu = bcb.solve_on_mesh(other, points, segments, aero=aero)
                    if released.success and released.objective > runs[-1][1].objective:
                        runs.append((released.mesh.describe() + f" (t_f released from {other.phase('burn2').tf:.0f} s)",
                                     released, cpu))
            for mesh, sol, cpu in runs:
                d = bcb.phase_summary(sol)
                row = dict(basin=label, mesh=mesh, status=sol.status.value, mass_fraction=sol.objective,
                           final_time_s=d["final_time_s"], coast_s=d["coast_s"], sweep_deg=d["coast_sweep_deg"],
                           iterations=sol.iterations, cpu_s=cpu, rea_vs_it_pct=_vs_rea(sol.objective),
                           summary=d, load=_load())
                basin_rows.append(row)
                print(f"{label:34} {mesh:44} {row['status']:10} {row['mass_fraction']:10.7f} "
                      f"{row['final_time_s']:8.1f} {row['coast_s']:9.1f} {row['iterations']:4d} {cpu:7.1f} "
                      f"{row['rea_vs_it_pct']:+8.2f}%", flush=True)
            if held is not None and runs[-1][1].success:
                finest_held.append(runs[-1][1])
            n = len(bcb.N_CONTINUATION)   # the continuation's two finest meshes agree to 4 significant digits?
            finest, previous = basin_rows[-len(runs) + n - 1], basin_rows[-len(runs) + n - 2]
            finest["digits_stable"] = bool(abs(finest["mass_fraction"] - previous["mass_fraction"]) < 5e-6)
            if held is None:
                check = bcb.coast_drag_check(sol, aero=aero)
                finest["coast_drag_check"] = check
                print(f"  best: coast sweep {d['coast_sweep_deg']:.1f} deg, Kepler coast {d['kepler_coast_s']:.0f} s vs half "
                      f"its period {d['half_period_s']:.0f} s; apogee {d['coast_apogee_km']:.1f} km, perigee "
                      f"{d['coast_perigee_km']:.1f} km; patched conic (impulsive insertion {d['impulsive_insertion_dv_m_s']:.1f} m/s"
                      f" at apogee) {d['impulsive_mass_fraction']:.7f} vs finite burn {sol.objective:.7f}; "
                      f"coast drag neglected {check['drag_delta_v_m_s']:.3f} m/s (peak q {check['max_dynamic_pressure_pa']:.2f} Pa); "
                      f"burn floors slack {d['burn1_floor_slack_g']:.3f} / {d['burn2_floor_slack_g']:.3f} g; glide "
                      f"propellant {d['glide_propellant_kg']:.2f} kg", flush=True)
            if held is None and figure is not None and aero == "simplified":
                plot_burn_coast_burn(sol, seed, figure, title=f"Table 8.1, {aero} aero: best ({mesh}), "
                                                                f"m_f/m_o = {sol.objective:.6f}")
                print(f"  figure: {figure}", flush=True)
        out["models"][aero] = dict(single_phase_20=dict(mass_fraction=seed.objective, final_time_s=seed.phase().tf,
                                                        status=seed.status.value),
                                   coast_map=map_rows, basins=basin_rows, cpu_s=time.process_time() - t0)
        print(f"## {aero}: {time.process_time() - t0:.0f} s CPU, load {_load()}", flush=True)
    out["load_end"] = _load()
    _save("coast", out)


def optima(points=(20, 30, 40), max_wall_s: float = 300.0) -> None:
    """Rea's single-phase Table 8.1 problem (D², his method) in N, from the bootstrap (App. E guess t_f = 700 s)
    by continuation, each solve capped at ``max_wall_s``; then the converged burn–coast–burn table
    (``coast`` section, run now if bench/results_rea.json does not have it). The single phase puts the
    cut-off and the re-ignition inside one polynomial, so its optimum moves with N (docs)."""
    print(f"# Table 8.1, single phase (Rea's formulation), D², load {_load()}", flush=True)
    rows, previous = [], None
    print(f"{'N':>3} {'status':10} {'m_f/m_o':>10} {'t_f [s]':>8} {'it':>5} {'CPU [s]':>7} {'Rea vs it':>9}")
    for n in points:
        t = time.process_time()
        if previous is None:
            sol = cold_start(single, n, second_order=True).solution
        else:
            problem = single.setup()
            solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=True))
            sol = solver.solve(primal_guess(previous, solver.transcribed.mesh), max_wall_time=max_wall_s)
        previous = sol if sol.success else previous
        row = dict(formulation="single phase (Rea)", nodes=n, status=sol.status.value, mass_fraction=sol.objective,
                   final_time_s=sol.phase().tf, iterations=sol.iterations, cpu_s=time.process_time() - t,
                   rea_vs_it_pct=_vs_rea(sol.objective), load=_load())
        rows.append(row)
        print(f"{n:3d} {row['status']:10} {row['mass_fraction']:10.7f} {row['final_time_s']:8.1f} "
              f"{row['iterations']:5d} {row['cpu_s']:7.1f} {row['rea_vs_it_pct']:+8.2f}%", flush=True)
    _save("optima", {"load": _load(), "single_phase": rows})
    merged = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    if "coast" not in merged:
        coast_optima()
        merged = json.loads(RESULTS.read_text())
    print("# converged burn-coast-burn basins (bench/results_rea.json 'coast'; finest mesh of each)")
    for aero, model in merged["coast"]["models"].items():
        finest = {}
        for row in model["basins"]:
            finest[row["basin"]] = row
        for basin, row in finest.items():
            print(f"{aero:10} {basin:34} {row['mass_fraction']:10.7f} t_f {row['final_time_s']:7.1f} s  "
                  f"Rea vs it {row['rea_vs_it_pct']:+.2f}%  ({row['mesh']})")


def d2(points=(20, 40)) -> None:
    from ps_guidance.problems.rea import (launch2d_cartesian, launch2d_normal_tangential, launch2d_radial_transverse,
                                          launch2d_radial_transverse_d2)
    from ps_guidance.problems.rea.checks import between_node_check
    print(f"# 2-D launch D vs D², load {_load()}")
    cases = (("Cartesian", "D", launch2d_cartesian, False), ("Cartesian", "D²", launch2d_cartesian, True),
             ("radial-transverse", "D", launch2d_radial_transverse, False),
             ("radial-transverse", "D²", launch2d_radial_transverse_d2, True),
             ("normal-tangential", "D", launch2d_normal_tangential, False))
    rows = []
    for n in points:
        for system, method, module, second in cases:
            res = cold_start(module, n, second_order=second)
            sol = res.solution
            check = between_node_check(sol)
            row = dict(system=system, method=method, nodes=n, status=sol.status.value, cost=sol.objective,
                       final_mass_kg=sol.phase().states["m"][-1], tf=sol.phase().tf, iterations=sol.iterations,
                       solve_ms=1e3 * sol.solve_time_s, bootstrap_iterations=res.total_iterations,
                       bootstrap_s=res.total_solve_time_s, n_variables=res.solver.transcribed.n_variables,
                       check=check.as_dict())
            rows.append(row)
            print(f"N={n} {system:18s} {method:2s} {row['status']:8s} F={row['cost']:.6f} m_f={row['final_mass_kg']:.1f} "
                  f"tf={row['tf']:.1f} it={row['iterations']} {row['solve_ms']:.0f} ms (bootstrap {row['bootstrap_iterations']} it "
                  f"{row['bootstrap_s']:.2f}s) nvar={row['n_variables']} | flown: q {check.max_dynamic_pressure:.0f} Pa "
                  f"a {check.max_sensed_acceleration_g:.2f} g dh {check.terminal_errors['altitude_m'] / 1e3:.1f} km", flush=True)
    _save("d2", rows)


def goddard() -> None:
    from ps_guidance.problems import get
    from ps_guidance.problems.rea import goddard_single_stage
    from ps_guidance.solve import Solver
    from ps_guidance.transcription import transcribe
    rows = []
    for bounds in ("physical", "thesis"):
        for n in (20, 40, 60, 80):
            sol = Solver(transcribe(goddard_single_stage.setup(thrust_bounds=bounds), points=n)).solve()
            rows.append(dict(problem=f"single stage ({bounds})", nodes=n, h_f_km=sol.objective / 1e3,
                             tf=sol.phase().tf, min_T=float(sol.phase().controls["T"].min()), iterations=sol.iterations))
            print(rows[-1], flush=True)
    entry = get("goddard_two_stage")
    for points in ((20, 30), (40, 60), (60, 80), (80, 100)):
        problem = entry.setup()
        sol = Solver(transcribe(problem, make_mesh(problem, {"stage1": points[0], "stage2": points[1]}))).solve()
        rows.append(dict(problem="two stage (core goddard_two_stage)", nodes=points, h_f_km=sol.objective / 1e3,
                         ts=sol.phases[0].tf, tf=sol.phases[1].tf, iterations=sol.iterations))
        print(rows[-1], flush=True)
    _save("goddard", rows)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 5
    args = [a for a in args if not a.isdigit()] or ["goddard", "d2", "timing", "optima", "coast"]
    for section in args:
        {"timing": lambda: timing(repeat), "optima": optima, "d2": d2, "goddard": goddard,
         "coast": coast_optima}[section]()
