"""NPSAT1 time-optimal magnetic slews (Yan 2006, Sec. 3.3.4): the benchmark optimum, its bang-bang structure
checked by the switching functions, the local minima, and the real-time study over start times.

Real-time study (Sec. 3.3.4.5): t0 is fixed (not a variable) and stepped over about one orbit. For each start
time the same built NLP is solved

* **cold**: from the problem's own guess (straight line between the end conditions, zero dipoles) at t0;
* **warm**: from the previous start time's solution *translated* to the new t0 (node values, primal and dual,
  unchanged; only the times move), into the warm IPOPT instance. The chain goes forward over the orbit and,
  for the envelope, backward as well.

Classification: a solve is **optimal** when its slew time is within ``optimal_tolerance`` (0.2 %) of the best
time any of the three solves found at that start time, **feasible only** when it converged to something
longer (a local minimum), **failed** when IPOPT did not converge. Yan's reference is the lower envelope of his
cold starts; with three independent solves per start time ours is the same idea.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ps_guidance.problems.yan import npsat1_slew as slew
from ps_guidance.solve import Guess, PhaseGuess, Solution, Solver, WarmStartOptions
from ps_guidance.transcription import Mesh, transcribe


def translated_guess(solution: Solution, mesh, t0: float) -> Guess:
    """``solution`` moved to start at ``t0``: same node values and dual densities, same duration."""
    phase = solution.phases[0]
    duration = phase.tf - phase.t0
    return Guess(mesh, {phase.name: PhaseGuess(float(t0), float(t0 + duration), dict(phase.states),
                                               dict(phase.controls),
                                               dict(phase.dual_densities) if phase.dual_densities else None)},
                 dict(solution.static_parameters), dict(solution.boundary_multipliers))


def slew_structure(solution: Solution) -> dict:
    """Bang-bang check (Fig. 3.3) and the figures of Figs. 3.2–3.7 for one solution with costates."""
    phase = solution.phase()
    t = phase.time
    w = [phase.states[n] for n in slew.RATE_NAMES]
    q = [phase.states[n] for n in slew.QUATERNION_NAMES]
    m = np.array([phase.controls[n] for n in slew.CONTROL_NAMES])
    s = np.array(slew.switching_functions(t, w, q, [phase.costates[n] for n in slew.RATE_NAMES]))
    saturated = np.abs(m) > 0.97 * slew.MAX_DIPOLE
    agree = np.sign(m) == -np.sign(s)
    switches = [int(np.sum(np.diff(np.sign(row[np.abs(row) > 1.0])) != 0)) for row in m]
    b = np.array(slew.body_field(t, q))
    cos_angle = np.sum(m * b, axis=0) / (np.linalg.norm(m, axis=0) * np.linalg.norm(b, axis=0) + 1e-30)
    angle = np.degrees(np.arccos(np.clip(cos_angle, -1.0, 1.0)))
    norm = np.sqrt(np.sum(np.array(q) ** 2, axis=0))
    return {
        "slew_time_s": float(phase.tf - phase.t0), "start_s": float(phase.t0), "mid_slew_s": float(0.5 * (phase.t0 + phase.tf)),
        "saturated_node_fraction": float(saturated.mean()),
        "switching_sign_agreement_saturated": float(agree[saturated].mean()) if saturated.any() else None,
        "switching_sign_agreement_all": float(agree.mean()),
        "switches_per_axis": switches,
        "max_abs_q1": float(np.max(np.abs(q[0]))), "max_abs_q2": float(np.max(np.abs(q[1]))),
        "mean_dipole_field_angle_deg": float(np.mean(angle)),
        "quaternion_norm_error": float(np.max(np.abs(norm - 1.0))),
    }


def field_maximum_time(t_from: float = 0.0, t_to: float | None = None) -> float:
    """First maximum of |B| along the orbit after ``t_from`` (Yan's t₁ = 1211.2 s, Eq. 3.47)."""
    t_to = slew.ORBIT_PERIOD / 2 if t_to is None else t_to
    from ps_guidance.problems.yan import magnetic
    t = np.linspace(t_from, t_to, 20001)
    b = magnetic.dipole_field_orbit(t, slew.RADIUS, slew.ORBIT_RATE, slew.INCLINATION, slew.RAAN)
    return float(t[np.argmax(np.linalg.norm(np.array(b), axis=0))])


@dataclass
class SweepRecord:
    start_s: float
    kind: str            # cold | warm-forward | warm-backward
    slew_time_s: float
    success: bool
    iterations: int
    solve_time_s: float
    cpu_time_s: float


@dataclass
class SweepResult:
    start_times: np.ndarray
    records: list = field(default_factory=list)
    optimal_tolerance: float = 2e-3

    def by_kind(self, kind: str) -> list[SweepRecord]:
        return [r for r in self.records if r.kind == kind]

    def best(self) -> np.ndarray:
        best = np.full(self.start_times.size, np.inf)
        index = {float(t): i for i, t in enumerate(self.start_times)}
        for r in self.records:
            if r.success:
                i = index[r.start_s]
                best[i] = min(best[i], r.slew_time_s)
        return best

    def classify(self, kind: str) -> dict:
        best = self.best()
        index = {float(t): i for i, t in enumerate(self.start_times)}
        records = self.by_kind(kind)
        optimal = feasible = failed = 0
        for r in records:
            if not r.success:
                failed += 1
            elif r.slew_time_s <= best[index[r.start_s]] * (1 + self.optimal_tolerance):
                optimal += 1
            else:
                feasible += 1
        n = max(len(records), 1)
        times = np.array([r.solve_time_s for r in records]) if records else np.zeros(1)
        cpu = np.array([r.cpu_time_s for r in records]) if records else np.zeros(1)
        its = np.array([r.iterations for r in records]) if records else np.zeros(1)
        return {"samples": len(records), "optimal": optimal, "feasible_only": feasible, "failed": failed,
                "optimal_fraction": optimal / n, "feasible_only_fraction": feasible / n, "failed_fraction": failed / n,
                "solve_time_median_s": float(np.median(times)), "solve_time_mean_s": float(np.mean(times)),
                "solve_time_p90_s": float(np.percentile(times, 90)), "cpu_time_median_s": float(np.median(cpu)),
                "iterations_median": float(np.median(its))}

    def summary(self) -> dict:
        best = self.best()
        finite = best[np.isfinite(best)]
        return {"start_times": int(self.start_times.size),
                "start_spacing_s": float(np.diff(self.start_times).mean()) if self.start_times.size > 1 else 0.0,
                "slew_time_min_s": float(finite.min()) if finite.size else None,
                "slew_time_max_s": float(finite.max()) if finite.size else None,
                "start_of_min_s": float(self.start_times[np.argmin(best)]) if finite.size else None,
                **{kind: self.classify(kind) for kind in ("cold", "warm-forward", "warm-backward")
                   if self.by_kind(kind)}}


class SlewStudy:
    """One built fixed-t0 NLP (``points`` LGL points) reused for every start time; the free-t0 benchmark NLP
    is built on first use."""

    def __init__(self, points: int = 32):
        self.points = points
        self.problem = slew.setup(t0=slew.START_GUESS)
        self.mesh = Mesh.uniform(self.problem, points, 1)
        self.solver = Solver(transcribe(self.problem, self.mesh), warm_options=WarmStartOptions.real_time())
        self._free = None

    # -- benchmark: t0 free -------------------------------------------------------------------------
    def optimum(self) -> tuple[Solution, dict]:
        if self._free is None:
            problem = slew.setup()
            self._free = Solver(transcribe(problem, Mesh.uniform(problem, self.points, 1)))
        started = time.process_time()
        solution = self._free.solve()
        cpu = time.process_time() - started
        figures = {"success": solution.success, "iterations": solution.iterations,
                   "solve_time_s": solution.solve_time_s, "cpu_time_s": cpu,
                   "field_maximum_s": field_maximum_time(), **slew_structure(solution)}
        return solution, figures

    # -- fixed t0 -------------------------------------------------------------------------------------
    def solve_at(self, t0: float, guess=None, *, warm: bool, costates: bool = False, max_iter: int = 1500) -> Solution:
        self.solver.set_time("slew", t0=float(t0), tf=(float(t0) + 60.0, float(t0) + 1200.0))
        if guess is None:
            guess = slew.linear_guess(self.mesh, t0)
        elif isinstance(guess, Solution):
            guess = translated_guess(guess, self.mesh, t0)
        return self.solver.solve(guess, warm=warm, max_iter=max_iter, costates=costates)

    def local_minima(self, t0: float = slew.START_GUESS, guesses: int = 10, seed: int = 0) -> dict:
        """Yan Sec. 3.3.4.4: cold starts from arbitrary guesses at a fixed t0; distinct converged slew times."""
        rng = np.random.default_rng(seed)
        found: dict[float, int] = {}
        failed = 0
        for _ in range(guesses):
            solution = self.solve_at(t0, slew.random_guess(self.problem, self.mesh, rng, t0=t0), warm=False)
            if not solution.success:
                failed += 1
                continue
            key = round(solution.objective, 1)
            found[key] = found.get(key, 0) + 1
        default = self.solve_at(t0, None, warm=False)
        return {"start_s": t0, "guesses": guesses, "failed": failed,
                "minima_s": {str(k): v for k, v in sorted(found.items())},
                "default_guess_s": default.objective if default.success else None}

    def sweep(self, start_times, *, cold: bool = True, backward: bool = True, progress=None) -> SweepResult:
        start_times = np.asarray(start_times, float)
        result = SweepResult(start_times)

        def run(t0, guess, warm, kind):
            c0 = time.process_time()
            solution = self.solve_at(t0, guess, warm=warm)
            cpu = time.process_time() - c0
            result.records.append(SweepRecord(float(t0), kind, float(solution.objective), solution.success,
                                              solution.iterations, solution.solve_time_s, cpu))
            return solution

        first = run(start_times[0], None, False, "cold")
        cold_solutions = {0: first}
        if cold:
            for i, t0 in enumerate(start_times[1:], start=1):
                cold_solutions[i] = run(t0, None, False, "cold")
                if progress:
                    progress(f"cold {i + 1}/{start_times.size}")
        previous = first
        for t0 in start_times[1:]:
            solution = run(t0, previous, True, "warm-forward")
            if solution.success:
                previous = solution
        if backward:
            last = cold_solutions.get(start_times.size - 1) or previous
            previous = last
            for t0 in start_times[-2::-1]:
                solution = run(t0, previous, True, "warm-backward")
                if solution.success:
                    previous = solution
        return result


def orbit_start_times(count: int, first: float = 0.0, span: float | None = None) -> np.ndarray:
    """``count`` start times evenly over one orbit (Yan: 1000, ≈5 s apart)."""
    span = slew.ORBIT_PERIOD if span is None else span
    return first + span * np.arange(count) / count


__all__ = ["SlewStudy", "SweepResult", "SweepRecord", "translated_guess", "slew_structure", "orbit_start_times",
           "field_maximum_time"]
