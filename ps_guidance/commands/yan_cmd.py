"""Yan (2006) scenarios flown offline: ``ps-guidance fly NAME [--json] [--seed N] [--samples K]``.

``fly-yan NAME`` is the deprecated alias (it says so on stderr and runs the same thing). NAME (listed by
``fly --help``):

* pendulum cases ``pendulum-nominal``, ``pendulum-noisy``, ``pendulum-delay-compensated``,
  ``pendulum-delay-uncompensated`` (and ``...-quiet`` noise-free delay variants): settle times, initial force,
  outer/inner solve-time medians, costate check (``pendulum_costate_max_error_N``);
* ``npsat1-slew``: the free-t0 optimum (slew time, start, switching-function agreement) and a short
  warm/cold start-time sweep (``--samples`` start times, default 6, 5.75 s apart as in Yan) with the
  converged/optimal fractions;
* ``magnetic-case1`` / ``magnetic-case2``: eccentric-orbit RHC with the PS law (``--samples`` updates,
  default 300 = 2.2 orbits; Yan 1000) and the PS-vs-Riccati gain comparison.

JSON keys are the figures named above (see docs/yan.md). Progress goes to stderr.
"""
from __future__ import annotations

import json
import sys

PENDULUM_PREFIX = "pendulum-"
DESCRIPTIONS = {
    "pendulum-nominal": "Yan 2.4 inverted pendulum: 32-point outer loop every 0.5 s + inner LTV loop, no noise",
    "pendulum-noisy": "pendulum with Eq. 2.100/2.101 process and measurement noise, EKF",
    "pendulum-delay-compensated": "pendulum, Eq. 2.104 delays (0.12/0.012 s), 16 points, noise, state prediction",
    "pendulum-delay-uncompensated": "pendulum, Eq. 2.104 delays, 16 points, noise, late results flown as they are",
    "pendulum-delay-compensated-quiet": "pendulum, Eq. 2.104 delays with prediction, no noise",
    "pendulum-delay-uncompensated-quiet": "pendulum, Eq. 2.104 delays without prediction, no noise",
    "npsat1-slew": "Yan 3.3 NPSAT1 time-optimal magnetic slew: free-t0 optimum + warm/cold start-time sweep",
    "magnetic-case1": "Yan 3.4 PS magnetic control law, e = 0.1, inertia case 1: RHC run + law vs Riccati",
    "magnetic-case2": "Yan 3.4 PS magnetic control law, e = 0.1, inertia case 2: RHC run + law vs Riccati",
}
NAMES = tuple(DESCRIPTIONS)


def add_yan_options(parser) -> None:
    """The options Yan's scenarios take (shared by ``fly`` and the deprecated ``fly-yan``)."""
    parser.add_argument("--samples", type=int, default=None,
                        help="Yan: sweep start times (npsat1-slew) / RHC updates (magnetic-case*)")


def register(subparsers) -> None:
    fly = subparsers.add_parser("fly-yan", help="deprecated alias of `fly NAME` for Yan (2006) scenarios")
    fly.add_argument("name", choices=NAMES, help=" | ".join(NAMES))
    fly.add_argument("--json", action="store_true", help="print one JSON object")
    fly.add_argument("--seed", type=int, default=0, help="noise seed (pendulum)")
    add_yan_options(fly)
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
    print(f"fly-yan is deprecated: use `ps-guidance fly {args.name}` (same figures)", file=sys.stderr, flush=True)
    return run_yan(args.name, args.json, args.seed, args.samples)


def run_yan(name: str, as_json: bool, seed: int | None, samples: int | None) -> int:
    print(f"flying {name}: {DESCRIPTIONS[name]}", file=sys.stderr, flush=True)
    figures = scenario_figures(name, 0 if seed is None else seed, samples)
    if as_json:
        print(json.dumps(figures))
    else:
        print(json.dumps(figures, indent=2))
    return 0
