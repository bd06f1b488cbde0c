"""Benchmarks and studies for the Rea (2001) launch problems (not tests: heavy, timed, printed).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_rea.py [timing] [optima] [d2] [goddard] [--repeat 5]

* ``timing``  — 3-D single-stage guidance problem (Table 8.1) at 20/30/40 nodes in three variants
  (``TIMING_VARIANTS``: Rea's D² with pinned node-1 controls; D with roll fixed and node-1 controls free;
  the same with the real-time early exit): cold (one cold IPOPT solve from the converged primal) and warm
  (re-solve after a small perturbation of the lift-off state, primal + dual warm start through
  ``Solver.solve(previous)``), medians of ``--repeat`` runs, side by side with ratios; machine load printed.
* ``optima``  — local-optima study of the same problem: short-coast basin (App. E guess t_f = 700 s) and
  the half-orbit-coast basin (seeded with t_f ≥ 2000 s, then released) at N = 20 … 80.
* ``coast``   — burn–coast–burn formulation (``rea_ascent_single_stage_coast``): basins by t_f cap, N continuation.
* ``d2``      — 2-D launch, D vs D² in three coordinate systems at 20 and 40 nodes (cost, iterations, time).
* ``goddard`` — single-stage (both thrust variants) and the core's two-stage Goddard at increasing N.

Results are also written to bench/results_rea.json (merged per section).
"""
from __future__ import annotations

import json
import os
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


def coast_optima(meshes=({"burn1": 20, "coast": 8, "burn2": 10}, {"burn1": 30, "coast": 8, "burn2": 10},
                         {"burn1": 40, "coast": 10, "burn2": 12}, {"burn1": 60, "coast": 10, "burn2": 12}),
                 caps=(3000.0, 1100.0)) -> None:
    """Burn–coast–burn formulation (rea_ascent_single_stage_coast): each t_f cap seeds a basin from the
    single-phase 20-node plan, then N is raised by continuation."""
    from ps_guidance.problems.rea import ascent_single_stage_coast as bcb
    seed = cold_start(single, 20, second_order=True).solution
    rows = []
    for cap in caps:
        plan = seed
        for pts in meshes:
            t = time.perf_counter()
            res = bcb.cold_start(pts, plan=plan, setup_kwargs={"tf_max": cap})
            sol = res.solution
            row = dict(cap=cap, mesh=pts, status=sol.status.value, iterations=res.history[-1].iterations,
                       wall_s=time.perf_counter() - t, **bcb.phase_summary(sol))
            rows.append(row)
            print(row, flush=True)
            if sol.success:
                plan = sol
    _save("coast_optima", rows)


def optima(points=(20, 30, 40, 60, 80)) -> None:
    """Two basins of the Table 8.1 problem, each followed up in N."""
    print(f"# local optima, 3-D single stage, D², load {_load()}")
    rows = []
    for basin, kwargs, guess_tf in (("short coast (App. E guess tf=700 s)", {}, 700.0),
                                    ("half-orbit coast (seeded tf>=2000 s, then released)", {"tf_min": 2000.0}, 2700.0)):
        previous = None
        for n in points:
            t = time.perf_counter()
            if previous is None:
                def guess(problem, mesh, tf=guess_tf):
                    return single.initial_guess(problem, mesh, final_time=tf, range_angle=0.35 * tf / 700.0)
                module = type("M", (), dict(setup=single.setup, initial_guess=staticmethod(guess),
                                            BOOTSTRAP=single.BOOTSTRAP))
                res = cold_start(module, n, second_order=True, setup_kwargs=kwargs)
                seeded = res.solution
                if kwargs:   # release the seeding bound, re-solve from the seeded optimum
                    problem = single.setup()
                    solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=True))
                    sol = solver.solve(primal_guess(seeded, solver.transcribed.mesh))
                else:
                    sol = seeded
            else:
                problem = single.setup()
                solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=True))
                sol = solver.solve(primal_guess(previous, solver.transcribed.mesh))
            previous = sol if sol.success else previous
            row = dict(basin=basin, nodes=n, status=sol.status.value, objective=sol.objective, tf=sol.phase().tf,
                       iterations=sol.iterations, wall_s=time.perf_counter() - t)
            rows.append(row)
            print(f"{basin:52s} N={n:3d} {row['status']:10s} m_f/m_o={row['objective']:.6f} "
                  f"tf={row['tf']:7.1f} s it={row['iterations']:4d} {row['wall_s']:.1f}s", flush=True)
    _save("optima", rows)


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
