"""``ps-guidance fly-yan NAME [--json] [--seed N] [--samples K]``: Yan (2006) scenarios flown offline.

NAME (listed by ``fly-yan --help``):

* pendulum cases ``pendulum-nominal``, ``pendulum-noisy``, ``pendulum-delay-compensated``,
  ``pendulum-delay-uncompensated`` (and ``...-quiet`` noise-free delay variants): settle times, initial force,
  outer/inner solve-time medians, costate check (``pendulum_costate_max_error_N``);
* ``npsat1-slew``: the free-t0 optimum (slew time, start, switching-function agreement) and a short
  warm/cold start-time sweep (``--samples`` start times, default 6, 5.75 s apart as in Yan) with the
  converged/optimal fractions;
* ``magnetic-case1`` / ``magnetic-case2``: eccentric-orbit RHC with the PS law (``--samples`` updates,
  default 300 = 2.2 orbits; Yan 1000) and the PS-vs-Riccati gain comparison.

JSON keys are the figures named above (see docs/yan.md). Progress goes to stderr. To be folded into ``fly``.
"""
from __future__ import annotations

import json
import sys

PENDULUM_PREFIX = "pendulum-"
NAMES = ("pendulum-nominal", "pendulum-noisy", "pendulum-delay-compensated", "pendulum-delay-uncompensated",
         "pendulum-delay-compensated-quiet", "pendulum-delay-uncompensated-quiet", "npsat1-slew",
         "magnetic-case1", "magnetic-case2")


def register(subparsers) -> None:
    fly = subparsers.add_parser("fly-yan", help="offline closed-loop Yan (2006) scenarios (pendulum, NPSAT1)")
    fly.add_argument("name", choices=NAMES, help=" | ".join(NAMES))
    fly.add_argument("--json", action="store_true", help="print one JSON object")
    fly.add_argument("--seed", type=int, default=0, help="noise seed (pendulum)")
    fly.add_argument("--samples", type=int, default=None, help="sweep start times (slew) / RHC updates (magnetic)")
    fly.set_defaults(func=run_fly_yan)


def scenario_figures(name: str, seed: int = 0, samples: int | None = None) -> dict:
    if name.startswith(PENDULUM_PREFIX):
        from dataclasses import replace

        from ps_guidance.yan.pendulum_flight import PENDULUM_CASES, costate_check, fly_pendulum
        case = replace(PENDULUM_CASES[name[len(PENDULUM_PREFIX):]], seed=seed)
        figures = dict(fly_pendulum(case).figures)
        check = costate_check(case.points)
        figures["pendulum_costate_max_error_N"] = check["max_abs_error_N"]
        figures["description"] = case.description
        return figures
    if name == "npsat1-slew":
        import numpy as np

        from ps_guidance.yan.slew_study import SlewStudy
        study = SlewStudy(32)
        solution, optimum = study.optimum()
        count = samples or 6
        starts = optimum["start_s"] + 5.75 * np.arange(count)
        sweep = study.sweep(starts, backward=False)
        return {"optimum": optimum, "sweep": sweep.summary()}
    if name.startswith("magnetic-case"):
        from ps_guidance.yan.stabilization import compare_laws, disturbance_ratios, fly_stabilization
        case = int(name[-1])
        run = fly_stabilization(case, samples=samples or 300)
        return {"rhc": run.figures, "law_vs_riccati": compare_laws(case, repeats=1),
                "disturbance_ratios_case1_over_case2": disturbance_ratios()}
    raise KeyError(name)


def run_fly_yan(args) -> int:
    print(f"flying {args.name}", file=sys.stderr, flush=True)
    figures = scenario_figures(args.name, args.seed, args.samples)
    if args.json:
        print(json.dumps(figures))
    else:
        print(json.dumps(figures, indent=2))
    return 0
