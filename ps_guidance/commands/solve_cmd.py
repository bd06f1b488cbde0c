"""``ps-guidance problems`` and ``ps-guidance solve PROBLEM``.

``solve --json`` prints one JSON object. Stable keys (other tools read them):

=================  =====================================================================
problem            registry name
nodes              N = LGL points per segment (thesis convention), or {phase: N} if they differ
segments           segments per phase
total_points       Σ N_k over all phases and segments
objective          J in the problem's stated sense (min or max)
sense              "minimize" | "maximize"
status             SOLVED | ACCEPTABLE | MAX_ITER | TIME_LIMIT | INFEASIBLE | FAILED
return_status      IPOPT's return_status string
success            true for SOLVED/ACCEPTABLE
iterations         IPOPT iterations
build_time_s       transcription + nlpsol construction (both cold and warm instances), s
solve_time_s       wall time of the IPOPT call, s
max_defect         max |collocation defect| in units of the state scale
max_violation      max bound/constraint violation (scaled)
reference          published/analytic value or null; reference_units, reference_source
relative_error     (objective - reference)/|reference| or null
between_node_error max scaled state error between nodes (re-integration), only with --check
=================  =====================================================================
"""
from __future__ import annotations

import json
import math


def register(subparsers) -> None:
    listing = subparsers.add_parser("problems", help="list the named benchmark problems")
    listing.set_defaults(func=run_problems)

    solve = subparsers.add_parser("solve", help="solve a named problem with LGL + IPOPT")
    solve.add_argument("problem", help="problem name (see `ps-guidance problems`)")
    solve.add_argument("--nodes", type=int, default=None,
                       help="N = LGL points per segment (thesis convention; polynomial degree N-1)")
    solve.add_argument("--segments", type=int, default=None, help="LGL segments per phase")
    solve.add_argument("--d2", action="store_true", help="D² method for declared second-order pairs")
    solve.add_argument("--check", action="store_true", help="re-integrate between nodes and report the error")
    solve.add_argument("--plot", metavar="FILE", default=None, help="write states and controls to FILE (png/pdf)")
    solve.add_argument("--json", action="store_true", help="print one JSON object (keys documented in docs/core.md)")
    solve.set_defaults(func=run_solve)


def run_problems(args) -> int:
    from ps_guidance.problems import REGISTRY

    from ps_guidance.commands.fly_cmd import flight_names

    flights = flight_names()
    width = max(len(name) for name in (*REGISTRY, *flights))
    print("optimal-control problems (ps-guidance solve / report NAME):")
    for name, entry in REGISTRY.items():
        print(f"  {name:<{width}}  {entry.description}")
    print("flights and closed-loop scenarios (ps-guidance fly NAME):")
    for name, text in flights.items():
        print(f"  {name:<{width}}  {text}")
    return 0


def run_solve(args) -> int:
    from ps_guidance.problems import get
    from ps_guidance.solve import check_accuracy

    try:
        entry = get(args.problem)
    except KeyError as error:
        print(error.args[0])
        return 2
    # ProblemEntry.solve honours the module's cold-start / initial-guess hooks (Rea launches: App. E guess +
    # bootstrap), so the CLI converges where the problem's own linear guess would not.
    solver, solution = entry.solve(args.nodes, args.segments, second_order=True if args.d2 else None)
    transcribed = solver.transcribed
    problem, mesh = transcribed.problem, transcribed.mesh

    reference, reference_units, reference_source = entry.reference
    relative_error = ((solution.objective - reference) / abs(reference)
                      if reference not in (None, 0.0) and math.isfinite(solution.objective) else None)
    points = {name: m.points[0] for name, m in mesh.phases}
    nodes = next(iter(points.values())) if len(set(points.values())) == 1 else points
    report = {
        "problem": entry.name,
        "nodes": nodes,
        "segments": mesh.phases[0][1].n_segments,
        "total_points": sum(m.n_collocation_nodes for _, m in mesh.phases),
        "objective": solution.objective,
        "sense": problem.sense,
        "status": solution.status.value,
        "return_status": solution.return_status,
        "success": solution.success,
        "iterations": solution.iterations,
        "build_time_s": solver.build_time_s,
        "solve_time_s": solution.solve_time_s,
        "max_defect": solution.max_defect,
        "max_violation": solution.max_violation,
        "reference": reference,
        "reference_units": reference_units,
        "reference_source": reference_source,
        "relative_error": relative_error,
    }
    if args.check:
        report["between_node_error"] = check_accuracy(solution, transcribed).max_error
    if args.plot:
        _plot(solution, args.plot)
        report["plot"] = args.plot
    if args.json:
        print(json.dumps(report))
    else:
        print(f"{entry.name}: {solution.status.value} ({solution.return_status})")
        print(f"  mesh        {mesh.describe()}")
        print(f"  objective   {solution.objective:.12g}  ({problem.sense})"
              + (f"  reference {reference:.12g} {reference_units}, rel. error {relative_error:+.2e}"
                 if relative_error is not None else ""))
        print(f"  iterations  {solution.iterations}")
        print(f"  build       {1e3 * solver.build_time_s:.1f} ms")
        print(f"  solve       {1e3 * solution.solve_time_s:.1f} ms")
        print(f"  max defect  {solution.max_defect:.2e}")
        if args.check:
            print(f"  between-node error {report['between_node_error']:.2e}")
    return 0 if solution.success else 1


def _plot(solution, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")  # files only; never needs a display
    import matplotlib.pyplot as plt
    import numpy as np

    names = [(p, n, "state") for p in solution.phases for n in p.states]
    variables = sorted({n for _, n, _ in names}) + sorted({n for p in solution.phases for n in p.controls})
    figure, axes = plt.subplots(len(variables), 1, figsize=(7, 1.8 * len(variables)), sharex=True, squeeze=False)
    for axis, name in zip(axes[:, 0], variables):
        for phase in solution.phases:
            values = phase.states.get(name, phase.controls.get(name))
            if values is None:
                continue
            dense_t = np.linspace(phase.t0, phase.tf, 400)
            axis.plot(dense_t, phase.interpolate(dense_t)[name], lw=1)
            axis.plot(phase.time, values, ".", ms=4)
            axis.set_ylabel(f"{name} [{phase.units.get(name, '-')}]")
    axes[-1, 0].set_xlabel("t")
    figure.suptitle(solution.summary(), fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
