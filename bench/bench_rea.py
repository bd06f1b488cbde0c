"""Benchmarks and studies for the Rea (2001) launch problems (not tests: heavy, timed, printed).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/bench_rea.py [timing] [optima] [d2] [goddard] [--repeat 5]

* ``timing``  — 3-D single-stage guidance problem (Table 8.1), D², at 20/30/40 nodes: cold (the whole
  bootstrap from nothing, and one cold IPOPT solve from the converged primal) and warm (re-solve after a
  small perturbation of the initial state, primal + dual warm start through ``Solver.solve(previous)``),
  medians of ``--repeat`` runs, side by side with ratios; machine load printed.
* ``optima``  — local-optima study of the same problem: short-coast basin (App. E guess t_f = 700 s) and
  the half-orbit-coast basin (seeded with t_f ≥ 2000 s, then released) at N = 20 … 80.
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


def timing(repeat: int = 5) -> None:
    print(f"# 3-D single-stage (Table 8.1), D², load {_load()}, {os.cpu_count()} cpus")
    rows = []
    rng = np.random.default_rng(1)
    for n in (20, 30, 40):
        boot = [cold_start(single, n, second_order=True) for _ in range(max(1, repeat // 2))]
        solver, solution = boot[-1].solver, boot[-1].solution
        base = solution.phase().initial()
        cold_times, cold_iters = [], []
        for _ in range(repeat):
            sol = solver.solve(primal_guess(solution, solver.transcribed.mesh), warm=False)
            cold_times.append(sol.solve_time_s); cold_iters.append(sol.iterations)
        warm_times, warm_iters, warm_ok = [], [], 0
        for _ in range(repeat):
            perturbed = dict(base)
            for k in ("rx", "ry", "rz"):
                perturbed[k] = base[k] + rng.normal(0.0, 10.0)     # 10 m
            for k in ("vx", "vy", "vz"):
                perturbed[k] = base[k] + rng.normal(0.0, 0.5)      # 0.5 m/s
            solver.fix_initial_state("ascent", {k: v for k, v in perturbed.items() if k != "m"})
            sol = solver.solve(solution, costates=False)
            warm_times.append(sol.solve_time_s); warm_iters.append(sol.iterations); warm_ok += sol.success
        solver.reset_bounds()
        from ps_guidance.problems.rea._nlp import apply_extras  # noqa: F401  (bounds live in tp, reset keeps them)
        row = dict(nodes=n, objective=solution.objective, tf=solution.phase().tf,
                   bootstrap_s=statistics.median(b.total_solve_time_s for b in boot),
                   bootstrap_iterations=boot[-1].total_iterations,
                   cold_ms=1e3 * statistics.median(cold_times), cold_iterations=statistics.median(cold_iters),
                   warm_ms=1e3 * statistics.median(warm_times), warm_iterations=statistics.median(warm_iters),
                   warm_converged=f"{warm_ok}/{repeat}", build_s=solver.build_time_s)
        row["cold_over_warm"] = row["cold_ms"] / row["warm_ms"]
        rows.append(row)
        print(f"N={n}: J={row['objective']:.6f} tf={row['tf']:.1f}s | bootstrap {row['bootstrap_s']:.2f}s "
              f"({row['bootstrap_iterations']} it) | cold {row['cold_ms']:.0f} ms ({row['cold_iterations']:.0f} it) | "
              f"warm {row['warm_ms']:.1f} ms ({row['warm_iterations']:.0f} it, {row['warm_converged']} converged) | "
              f"cold/warm {row['cold_over_warm']:.1f}x | build {row['build_s']:.2f}s", flush=True)
    print(f"# load after: {_load()}")
    _save("timing", {"load": _load(), "rows": rows})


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
                                            extras=staticmethod(single.extras), BOOTSTRAP=single.BOOTSTRAP))
                res = cold_start(module, n, second_order=True, setup_kwargs=kwargs)
                seeded = res.solution
                if kwargs:   # release the seeding bound, re-solve from the seeded optimum
                    problem = single.setup()
                    solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=True),
                                          single.extras(problem))
                    sol = solver.solve(primal_guess(seeded, solver.transcribed.mesh))
                else:
                    sol = seeded
            else:
                problem = single.setup()
                solver = build_solver(problem, make_mesh(problem, n), TranscriptionOptions(second_order=True),
                                      single.extras(problem))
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
    args = [a for a in args if not a.isdigit()] or ["goddard", "d2", "timing", "optima"]
    for section in args:
        {"timing": lambda: timing(repeat), "optima": optima, "d2": d2, "goddard": goddard}[section]()
