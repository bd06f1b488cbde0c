"""NPSAT1 time-optimal magnetic slews (Yan 2006, Sec. 3.3.4): the benchmark optimum, its bang-bang structure
checked by the switching functions, the local minima, and the real-time study over start times.

Real-time study (Sec. 3.3.4.5): t0 is fixed (not a variable) and stepped over about one orbit. For each start
time the same built NLP is solved

* **cold**: from the problem's own guess (straight line between the end conditions, zero dipoles) at t0;
* **warm**: from the previous start time's solution *translated* to the new t0 (node values, primal and dual,
  unchanged; only the times move), into the warm IPOPT instance. The chain goes forward over the orbit and,
  for the envelope, backward as well.

Classification (:class:`SweepResult`): a solve is **optimal** when its slew time is within
``optimal_tolerance`` (0.2 %) of the best time the *other* kinds of solve found at that start time,
**feasible only** when it converged to something longer (a local minimum), **failed** when IPOPT did not
converge. Yan's reference is the lower envelope of his cold starts; ours never includes the kind judged.

The real-time re-solves (issue 7) use a segmented NLP (:class:`RealTimeSlew`), a branch-tracking guidance
(:class:`BranchPool`: several branches, polishing, exploration from a library of plans of earlier start
times) and :func:`real_time_sweep`; docs/yan.md §2 has the measurements.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ps_guidance.problems.yan import npsat1_slew as slew
from ps_guidance.solve import Guess, PhaseGuess, Solution, SolveStatus, Solver, SolverOptions, WarmStartOptions
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions, transcribe


def translated_guess(solution: Solution, mesh, t0: float) -> Guess:
    """``solution`` moved to start at ``t0``: same node values and dual densities, same duration."""
    return Guess.translated(solution, mesh, float(t0) - float(solution.phases[0].t0))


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
    status: str = ""     # SolveStatus value of the solution (the flown plan's, for the pool)


@dataclass
class SweepResult:
    """Records of a start-time sweep. Each kind of solve is judged against an **independent** reference:
    the shortest converged slew that the *other* kinds found at the same start time (a warm chain is never
    its own yardstick)."""

    start_times: np.ndarray
    records: list = field(default_factory=list)
    optimal_tolerance: float = 2e-3
    branch_solve_times: list = field(default_factory=list)    # each tracking re-solve of the branch pool (s)
    pool_steps: list = field(default_factory=list)            # the branch pool's per-step figures

    def by_kind(self, kind: str) -> list[SweepRecord]:
        return [r for r in self.records if r.kind == kind]

    def kinds(self) -> list[str]:
        return list(dict.fromkeys(r.kind for r in self.records))

    def best(self, exclude: str | None = None) -> np.ndarray:
        """Shortest converged slew per start time over all kinds except ``exclude`` (inf where none)."""
        best = np.full(self.start_times.size, np.inf)
        index = {float(t): i for i, t in enumerate(self.start_times)}
        for r in self.records:
            if r.success and r.kind != exclude and math.isfinite(r.slew_time_s):
                i = index[r.start_s]
                best[i] = min(best[i], r.slew_time_s)
        return best

    def classify(self, kind: str) -> dict:
        """optimal: within ``optimal_tolerance`` of the independent reference (or shorter); feasible only:
        converged but longer; failed: not converged. ``no_reference``: start times where no other kind
        converged (counted optimal if this kind converged); ``shorter_than_reference``: this kind beat the
        reference by more than the tolerance (the reference missed the optimum there). An extra column,
        ``envelope_fraction``: within the tolerance of the best of *all* kinds, this one included (the
        reference of the other kinds can itself be a local branch). ``solved_fraction``: the solver's own test,
        Yan's reading of "optimal" (SNOPT's optimality exit): IPOPT met its tolerance (SOLVED, not only the
        acceptable level), whatever branch it converged on."""
        reference = self.best(exclude=kind)
        envelope = self.best()
        index = {float(t): i for i, t in enumerate(self.start_times)}
        records = self.by_kind(kind)
        optimal = feasible = failed = no_reference = shorter = on_envelope = 0
        for r in records:
            ref = reference[index[r.start_s]]
            on_envelope += bool(r.success and r.slew_time_s <= envelope[index[r.start_s]] * (1 + self.optimal_tolerance))
            if not r.success:
                failed += 1
            elif not math.isfinite(ref):
                optimal += 1
                no_reference += 1
            elif r.slew_time_s <= ref * (1 + self.optimal_tolerance):
                optimal += 1
                shorter += r.slew_time_s < ref * (1 - self.optimal_tolerance)
            else:
                feasible += 1
        n = max(len(records), 1)
        times = np.array([r.solve_time_s for r in records]) if records else np.zeros(1)
        cpu = np.array([r.cpu_time_s for r in records]) if records else np.zeros(1)
        its = np.array([r.iterations for r in records]) if records else np.zeros(1)
        return {"samples": len(records), "optimal": optimal, "feasible_only": feasible, "failed": failed,
                "optimal_fraction": optimal / n, "feasible_only_fraction": feasible / n, "failed_fraction": failed / n,
                "no_reference": no_reference, "shorter_than_reference": shorter,
                "envelope_fraction": on_envelope / n,
                "solved_fraction": sum(r.status == "SOLVED" for r in records) / n,
                "cpu_time_p90_s": float(np.percentile(cpu, 90)),
                "solve_time_median_s": float(np.median(times)), "solve_time_mean_s": float(np.mean(times)),
                "solve_time_p90_s": float(np.percentile(times, 90)), "solve_time_max_s": float(np.max(times)),
                "cpu_time_median_s": float(np.median(cpu)), "cpu_time_mean_s": float(np.mean(cpu)),
                "iterations_median": float(np.median(its)), "iterations_p90": float(np.percentile(its, 90))}

    def envelope(self) -> np.ndarray:
        """Shortest converged slew per start time over every kind (NaN where none converged)."""
        best = self.best()
        return np.where(np.isfinite(best), best, np.nan)

    def flown_polish_summary(self) -> dict | None:
        """The branch pool's tolerance polish of its flown plans (``pool_steps``), None without a pool:
        ``kkt_before_fraction`` / ``kkt_after_fraction``, the fraction of start times whose planned / flown
        plan ended SOLVED (the solver's own test; a step without a plan counts as not); ``attempted`` (planned
        plan not SOLVED), ``polished``, ``failed`` and the failed polishes' last statuses (with IPOPT's
        return status where recorded); polish CPU median/p90 and iterations over the attempted ones (both
        attempts together); ``cpu_share``: the polishes' CPU over the steps' CPU (sum);
        ``slew_change_max_rel``: the largest |polished − planned| / planned slew time among flown polishes;
        ``by_attempt``: per attempt (1: :func:`flown_polish_options`, 2: the retry, 3: the adaptive barrier), how many ran, were
        accepted, their failures (``status (return_status)``), CPU median and max."""
        steps = [s for s in self.pool_steps if "planned_status" in s]
        if not steps:
            return None
        n = len(steps)
        attempted = [s for s in steps if s["polish_attempted"]]
        polished = [s for s in attempted if s["polished"]]

        def reason(status, return_status):
            text = status if status != "SOLVED" else "SOLVED but longer"
            return f"{text} ({return_status})" if return_status else text

        failed: dict[str, int] = {}
        for s in attempted:
            if not s["polished"]:
                key = reason(s["polish_status"], s.get("polish_return_status"))
                failed[key] = failed.get(key, 0) + 1
        by_attempt = {}
        for number in (1, 2, 3):
            runs = [s["polish_attempts"][number - 1] for s in attempted if len(s.get("polish_attempts", [])) >= number]
            fails: dict[str, int] = {}
            for a in runs:
                if not a["accepted"]:
                    key = reason(a["status"], a["return_status"])
                    fails[key] = fails.get(key, 0) + 1
            cpu_a = np.array([a["cpu_s"] for a in runs]) if runs else np.zeros(1)
            by_attempt[number] = {"ran": len(runs), "accepted": sum(a["accepted"] for a in runs),
                                  "failed_statuses": fails, "cpu_median_s": float(np.median(cpu_a)),
                                  "cpu_max_s": float(np.max(cpu_a)),
                                  "iterations_median": float(np.median([a["iterations"] for a in runs])) if runs else 0.0}
        cpu = np.array([s["polish_cpu_s"] for s in attempted]) if attempted else np.zeros(1)
        its = np.array([s["polish_iterations"] for s in attempted]) if attempted else np.zeros(1)
        change = [abs(s["polish_slew_change_s"]) / s["planned_slew_time_s"] for s in polished]
        return {"steps": n, "kkt_before_fraction": sum(s["planned_status"] == "SOLVED" for s in steps) / n,
                "kkt_after_fraction": sum(s["flown_status"] == "SOLVED" for s in steps) / n,
                "attempted": len(attempted), "polished": len(polished), "failed": len(attempted) - len(polished),
                "failed_statuses": failed, "by_attempt": by_attempt,
                "polish_cpu_median_s": float(np.median(cpu)), "polish_cpu_p90_s": float(np.percentile(cpu, 90)),
                "polish_iterations_median": float(np.median(its)), "polish_iterations_p90": float(np.percentile(its, 90)),
                "cpu_share": float(sum(s["polish_cpu_s"] for s in steps) / max(sum(s["cpu_s"] for s in steps), 1e-12)),
                "slew_change_max_rel": float(max(change)) if change else 0.0}

    def summary(self) -> dict:
        best = self.best()
        finite = best[np.isfinite(best)]
        return {"start_times": int(self.start_times.size),
                "start_spacing_s": float(np.diff(self.start_times).mean()) if self.start_times.size > 1 else 0.0,
                "slew_time_min_s": float(finite.min()) if finite.size else None,
                "slew_time_max_s": float(finite.max()) if finite.size else None,
                "start_of_min_s": float(self.start_times[np.argmin(best)]) if finite.size else None,
                **{kind: self.classify(kind) for kind in self.kinds()},
                **({"flown_polish": polish} if (polish := self.flown_polish_summary()) is not None else {})}


def set_slew_window(solver: Solver, t0: float) -> None:
    """Fix t0 and bound tf to [t0 + 60, t0 + 1200] s.

    A guess is clipped to these (the solver's current) bounds, not to the transcription's: before that core
    fix every guess at t0 ≳ 1700 s had its tf clipped to the build-time window (tf ≤ 2298.4 s), and the cold
    multi-start's three slew-time guesses were three identical solves (tests/solve/test_solver_bounds.py)."""
    solver.set_time("slew", t0=float(t0), tf=(float(t0) + 60.0, float(t0) + 1200.0))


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
        set_slew_window(self.solver, t0)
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
                                              solution.iterations, solution.solve_time_s, cpu,
                                              solution.status.value))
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




# ---- real-time re-solves (segmented mesh) ----------------------------------------------------------
#
# Why a different NLP from the 32-point benchmark: with one 32-point segment the dense differentiation
# matrix fills the KKT matrix, and a MUMPS factorisation costs 8–10 ms per IPOPT iteration on this
# machine; four 8-point segments cost about 2 ms. Controls may jump at the knots (a bang-bang control
# switches 9 times). The final q4 is left free: the dynamics preserve |q|, so fixing all four final
# components makes the equality Jacobian rank-deficient by one and IPOPT regularises every iteration.
REAL_TIME_POINTS = 8
REAL_TIME_SEGMENTS = 4
# Cold multi-start: the problem's own guess (straight line, zero dipoles) with these slew-time guesses.
# The slew time over an orbit ranges over 230–700 s; one duration alone lands in a longer local
# minimum or fails at many start times.
COLD_DURATIONS_S = (240.0, 400.0, 600.0)


def real_time_solver_options() -> SolverOptions:
    """Cold settings: no bound relaxation, so the dipoles stay within ±30 A·m² exactly."""
    return SolverOptions(ipopt={"bound_relax_factor": 0.0})


def real_time_warm_options() -> WarmStartOptions:
    """Warm re-solve settings. mu_init 1e-5 with pushes 1e-4: the bang-bang dipoles sit on their bounds,
    and a smaller barrier makes IPOPT crawl away from the translated point (measured, docs/yan.md).
    tol 1e-6, and an "acceptable" exit only with constraint violation ≤ 1e-6 and complementarity ≤ 1e-5:
    IPOPT's default acceptable_constr_viol_tol 1e-2 accepted plans 0.7 % longer than the converged ones."""
    return WarmStartOptions(mu_init=1e-5, push=1e-4, tol=1e-6, ipopt={
        "acceptable_tol": 1e-3, "acceptable_iter": 2, "acceptable_constr_viol_tol": 1e-6,
        "acceptable_compl_inf_tol": 1e-5, "acceptable_dual_inf_tol": 1e10, "bound_relax_factor": 0.0})


def pool_warm_options() -> WarmStartOptions:
    """The branch pool's second warm instance: a moderate barrier (mu_init 1e-2, pushes 1e-2) lets the
    re-solve leave the translated point and settle in a neighbouring, often shorter, minimum; strict exit
    (tol 1e-6, acceptable only at 1e-6)."""
    return WarmStartOptions(mu_init=1e-2, push=1e-2, tol=1e-6, ipopt={"bound_relax_factor": 0.0})


def flown_polish_options() -> WarmStartOptions:
    """The tolerance polish of the flown plan (``BranchPool(polish_flown=True)``): a warm re-solve from the
    plan's own primal and dual that must end SOLVED (IPOPT Solve_Succeeded), never at the acceptable level.

    * acceptable_iter 0 disables IPOPT's acceptable-level exit: the other warm options allow it (with dual
      infeasibility unbounded), and that is why about a fifth of the flown plans were not KKT points.
    * tol 1e-6: the tolerance of the other warm solves, so SOLVED means the same as theirs.
    * mu_init 1e-8 and pushes 1e-9 with warm_start_init_point (set by :class:`WarmStartOptions`): the plan
      is already feasible to 1e-6 and complementary to 1e-5, so the barrier starts below that and the bounds
      barely push the dipoles off their ±30 A·m² bounds; the re-solve stays at the point and only closes the
      dual and complementarity gaps instead of leaving for a neighbouring minimum (what the pool's own
      ``"pool"`` polisher, mu_init 1e-2, is meant to do)."""
    return WarmStartOptions(mu_init=1e-8, push=1e-9, tol=1e-6, ipopt={"acceptable_iter": 0, "bound_relax_factor": 0.0})


def flown_polish_retry_options() -> WarmStartOptions:
    """The second attempt of the tolerance polish, used only when the first (:func:`flown_polish_options`)
    failed: from the same unpolished plan, with the acceptable exit still off and tol 1e-6, but mu_init 1e-6
    and pushes 1e-6 (cap ``BranchPool.polish_flown_retry_max_iter``, 300). With the barrier and the pushes
    at 1e-8 / 1e-9 the iterates sit so close to the bounds that IPOPT can end in an error exit
    (Error_In_Step_Computation, Restoration_Failed) or crawl to the cap; 1e-6 gives it room. On the two
    reproduced failures (1977.2 s of the bench grid, 2451.7 s of the +14.38 s grid) it converged in 34 and
    12 iterations, the slew time 15 ms and 2 ms shorter; mu_init 1e-5 with mu_strategy adaptive, 1e-6
    adaptive and 1e-5 / pushes 1e-4 also converged on both, at more iterations
    (docs/yan.md §2, session 9, the second attempt)."""
    return WarmStartOptions(mu_init=1e-6, push=1e-6, tol=1e-6, ipopt={"acceptable_iter": 0, "bound_relax_factor": 0.0})


def flown_polish_adaptive_options() -> WarmStartOptions:
    """The third attempt of the tolerance polish, used only when the first two failed: the retry's start
    (mu_init 1e-6, pushes 1e-6, acceptable exit off, tol 1e-6) with IPOPT's adaptive barrier update
    (``mu_strategy adaptive``; cap ``BranchPool.polish_flown_adaptive_max_iter``, 300). The monotone update
    is what left the two session-9 failures of the +14.38 s grid: at 4551.0 s both attempts crawled to their
    caps (200, 300) and at 6448.9 s both ended in Error_In_Step_Computation. On the same unpolished plans
    this setting converged in 116 and 21 iterations (−0.60 s and −0.5 ms), the only one of six tried that
    converged on both within the slack; mu_init 1e-5 / pushes 1e-4 was SOLVED at 4551.0 s but 4.3 ms longer,
    over the slack (docs/yan.md §2, session 10)."""
    return WarmStartOptions(mu_init=1e-6, push=1e-6, tol=1e-6,
                            ipopt={"acceptable_iter": 0, "bound_relax_factor": 0.0, "mu_strategy": "adaptive"})


def slew_time(solution: Solution) -> float:
    """tf − t0 of a converged solution, NaN otherwise."""
    if not solution.success:
        return math.nan
    phase = solution.phase()
    return float(phase.tf - phase.t0)


class RealTimeSlew:
    """The fixed-t0 slew NLP on ``segments`` × ``points`` LGL points, built once, re-solved at each start
    time from the previous start time's solution (primal and dual vectors, times moved)."""

    def __init__(self, points: int = REAL_TIME_POINTS, segments: int = REAL_TIME_SEGMENTS):
        self.problem = slew.setup(t0=slew.START_GUESS, free_final_scalar=True)
        self.mesh = Mesh.of(slew=PhaseMesh.uniform(points, segments))
        self.transcribed = transcribe(self.problem, self.mesh, TranscriptionOptions(continuous_controls=False))
        self.solver = Solver(self.transcribed, real_time_solver_options(), real_time_warm_options())
        self._layout = self.transcribed.layouts["slew"]

    def set_start(self, t0: float) -> None:
        """Fix t0 and bound tf to [t0 + 60, t0 + 1200] s (:func:`set_slew_window`)."""
        set_slew_window(self.solver, t0)

    def translated(self, solution: Solution, t0: float) -> Solution:
        """``solution`` with its raw NLP vectors kept (exact duals) and t0, tf moved to start at ``t0``."""
        layout = self._layout
        x = solution.nlp.x.copy()
        duration = (x[layout.tf_index] - x[layout.t0_index]) * layout.time_scale
        x[layout.t0_index] = t0 / layout.time_scale
        x[layout.tf_index] = (t0 + duration) / layout.time_scale
        return replace(solution, nlp=replace(solution.nlp, x=x))

    def warm(self, t0: float, previous: Solution, *, max_iter: int = 500, costates: bool = False) -> Solution:
        """Re-solve at ``t0`` from the previous plan."""
        self.set_start(t0)
        if previous.nlp.layout_key != self.transcribed.layout_key:
            previous = Guess.from_solution(previous, self.mesh)      # e.g. the benchmark's 32-point plan
            return self.solver.solve(_moved_guess(previous, t0), warm=True, max_iter=max_iter, costates=costates)
        return self.solver.solve(self.translated(previous, t0), warm=True, max_iter=max_iter, costates=costates)

    def cold(self, t0: float, durations=COLD_DURATIONS_S, *, max_iter: int = 600,
             budget_s: float | None = 3.0, costates: bool = False, clock=time.perf_counter) -> tuple[Solution | None, dict]:
        """Multi-start from nothing: the straight-line, zero-dipole guess with each slew-time guess in turn,
        the shortest converged slew kept. Stops starting new guesses once ``budget_s`` is spent on ``clock``
        (wall by default; the sweep passes ``time.process_time`` so that its reference does not depend on
        the machine's load); the running solve is also cut at the budget."""
        self.set_start(t0)
        started = clock()
        started_wall = time.perf_counter()
        best, tried, iterations = None, [], 0
        for duration in durations:
            remaining = None if budget_s is None else budget_s - (clock() - started)
            if remaining is not None and remaining <= 0.0:
                break
            solution = self.solver.solve(slew.linear_guess(self.mesh, t0, duration), warm=False,
                                         max_iter=max_iter, max_wall_time=remaining, costates=costates, clock=clock)
            iterations += solution.iterations
            tried.append((duration, slew_time(solution)))
            if solution.success and (best is None or slew_time(solution) < slew_time(best)):
                best = solution
        record = {"wall_s": time.perf_counter() - started_wall, "iterations": iterations,
                  "starts": [{"duration_guess_s": d, "slew_time_s": t} for d, t in tried]}
        return best, record


class BranchPool:
    """Real-time guidance that tracks several local-minimum branches of T(t0) at once.

    Why: over an orbit the slew-time landscape has crossing branches (docs/yan.md §2, Fig.
    ``yan_slew_sweep.png``), and next to each branch lie near-duplicate minima 0.1–2 % apart (a switch one
    node earlier or later). A single warm chain follows its own branch smoothly past the crossings and drifts
    among the near-duplicates. The branches are long: the one that is best over t0 ≈ 2000–3700 s already
    exists at t0* (450 s there, against the 232.8 s optimum).

    At each start time, ``step(t0)``:

    * **track**: the leading plan is re-solved warm from its own previous solution, translated to ``t0``
      (the real-time chain's instance, :func:`real_time_warm_options`); of the other distinct branches
      (up to ``size`` − 1), the ``refresh_per_step`` re-solved longest ago are re-solved the same way (all of
      them when ``refresh_per_step`` is None). A plan whose re-solve fails keeps its place for ``patience``
      steps.
    * **polish** the shortest plan of this step (or, if the leader's re-solve failed, the leader translated):
      ``"cold"`` is cold IPOPT from its primal, ``"pool"`` a warm re-solve with a moderate barrier
      (:func:`pool_warm_options`). Both leave the point and often settle in a shorter neighbouring minimum;
      they land in different ones.
    * **explore** (``explore_per_step`` solves), in turn from a fixed cycle: the flown plan of an *earlier*
      start time ``lags_s`` back (the library; warm, translated), and the problem's straight-line guess with
      one of ``cold_durations`` (cold IPOPT). A plan translated far along the orbit meets another field and
      often lands on another branch.
    * **chain** (``chain``): the plain warm chain, a lineage of its own that the merge never replaces: its
      last converged plan re-solved warm (``chain_max_iter``, the sweep's single chain's cap); when the
      leader or a refreshed branch is that very plan, its converged re-solve is reused. The pool then never
      flies a longer plan than the single warm chain from the same seed.
    * **cold at the flown duration** (``cold_at_flown``): cold IPOPT from the problem's straight-line guess
      with the slew time flown at the previous start time (cap ``explore_max_iter``).
    * **merge**: plans within ``same_branch_tolerance`` in slew time *and* ``same_branch_dipole_rms`` in their
      dipole profiles (RMS, in units of 30 A·m²) are one branch; the shortest plan of this step is flown.
    * **polish the flown plan to tolerance** (``polish_flown``, on by default): the warm options allow IPOPT's
      acceptable-level exit, so the shortest plan is often not a KKT point (Yan's "optimal" is the solver's
      optimality exit). Unless it already ended SOLVED, it is re-solved once more, warm from its own primal
      and dual, with that exit disabled (:func:`flown_polish_options`, cap ``polish_flown_max_iter``). The
      polished plan is flown if it ended SOLVED and its slew time is not longer than the unpolished one's by
      more than ``polish_flown_slack`` (relative). If that first attempt is not accepted, a second one
      (``polish_flown_retry``, on by default: :func:`flown_polish_retry_options`, cap
      ``polish_flown_retry_max_iter``) re-solves the same unpolished plan with a larger barrier, under the
      same rule, and if that fails too, a third (``polish_flown_adaptive``, on by default:
      :func:`flown_polish_adaptive_options`, cap ``polish_flown_adaptive_max_iter``) with the adaptive
      barrier update; if none is accepted the unpolished plan is flown and every attempt is recorded.
      Unlike the ``polishers`` above, this re-solve is meant to stay at the point. By default (``polish_feeds_back=False``) the pool's branches and library keep the unpolished plan, so the
      pool's search is exactly the one without the polish and only the flown plan changes;
      ``polish_feeds_back=True`` puts the polished plan in their place.

    Iteration caps only (unless ``explore_budget_s`` caps the cold explorations' wall time): by default a
    step does the same work on a loaded machine.

    Honest real time: ``step`` refuses to go back in time, and the library holds only the flown plans of
    earlier steps; nothing computed for a later start time ever seeds an earlier one."""

    def __init__(self, realtime: RealTimeSlew, *, size: int = 8, refresh_per_step: int | None = 2,
                 polishers: tuple = ("cold", "pool"), explore_per_step: int = 1, explore_every: int = 1,
                 lags_s: tuple = (1380.0, 460.0, 920.0, 2300.0, 230.0, 1840.0),
                 cold_durations: tuple = (240.0, 400.0, 600.0), track_max_iter: int = 300,
                 explore_max_iter: int = 300, polish_max_iter: int = 200, patience: int = 2,
                 same_branch_tolerance: float = 2e-3, same_branch_dipole_rms: float | None = 0.25,
                 explore_budget_s: float | None = None, chain: bool = False, chain_max_iter: int = 500,
                 cold_at_flown: bool = False, polish_flown: bool = True, polish_flown_max_iter: int = 200,
                 polish_flown_slack: float = 1e-5, polish_feeds_back: bool = False, polish_flown_retry: bool = True,
                 polish_flown_retry_max_iter: int = 300, polish_flown_adaptive: bool = True,
                 polish_flown_adaptive_max_iter: int = 300):
        self.realtime = realtime
        self.size = size
        self.refresh_per_step = refresh_per_step
        self.polishers = tuple(polishers)
        self.explore_per_step, self.explore_every = explore_per_step, explore_every
        self.lags_s, self.cold_durations = tuple(lags_s), tuple(cold_durations)
        self.track_max_iter, self.explore_max_iter, self.polish_max_iter = track_max_iter, explore_max_iter, polish_max_iter
        self.patience = patience
        self.tolerance = same_branch_tolerance
        self.dipole_rms = same_branch_dipole_rms
        self.explore_budget_s = explore_budget_s             # optional wall cap of a cold exploration (s)
        self.chain, self.chain_max_iter = chain, chain_max_iter
        self.chain_plan: Solution | None = None  # the plain warm chain's last converged plan (its own lineage)
        self.cold_at_flown = cold_at_flown
        self.last_flown: Solution | None = None
        # the pool's second warm instance on the same NLP (same layout: plans move between the two as they are)
        self.solver = Solver(realtime.transcribed, real_time_solver_options(), pool_warm_options())
        # the tolerance polish of the flown plan: a third warm instance, with the acceptable-level exit disabled
        # (cap 200, like the other polishers: from the chain's acceptable-level plans near t0* the polish took
        # 1–258 iterations and moved the slew time by −2.4 s to −4e-4 s; at 100 three of 18 hit the cap)
        self.polish_flown, self.polish_flown_max_iter = polish_flown, polish_flown_max_iter
        self.polish_flown_slack, self.polish_feeds_back = polish_flown_slack, polish_feeds_back
        self.flown_polisher = (Solver(realtime.transcribed, real_time_solver_options(), flown_polish_options())
                               if polish_flown else None)
        # its second attempt, only after a failed first one: a fourth instance (flown_polish_retry_options)
        self.polish_flown_retry_max_iter = polish_flown_retry_max_iter
        self.flown_retry_polisher = (Solver(realtime.transcribed, real_time_solver_options(), flown_polish_retry_options())
                                     if polish_flown and polish_flown_retry else None)
        # its third, only after the first two failed: a fifth instance (flown_polish_adaptive_options)
        self.polish_flown_adaptive_max_iter = polish_flown_adaptive_max_iter
        self.flown_adaptive_polisher = (Solver(realtime.transcribed, real_time_solver_options(),
                                               flown_polish_adaptive_options())
                                        if polish_flown and polish_flown_adaptive else None)
        # the attempts in the order they are tried, (instance, iteration cap)
        self._flown_polish_ladder = [(solver, cap) for solver, cap in (
            (self.flown_polisher, polish_flown_max_iter), (self.flown_retry_polisher, polish_flown_retry_max_iter),
            (self.flown_adaptive_polisher, polish_flown_adaptive_max_iter)) if solver is not None]
        self.plans: list[Solution] = []          # distinct branches, the leader first
        self.misses: dict[int, int] = {}         # id(plan) -> consecutive failed re-solves
        self.library: list[tuple[float, Solution]] = []   # (start time, flown plan) of earlier steps
        self.last_t0 = -math.inf
        self.steps = 0
        self._cycle = [e for k in range(max(len(self.lags_s), len(self.cold_durations)))
                       for e in ((("library", self.lags_s[k]),) if k < len(self.lags_s) else ())
                       + ((("cold", self.cold_durations[k]),) if k < len(self.cold_durations) else ())]
        self._cursor = 0

    # -- bookkeeping -----------------------------------------------------------------------------------
    def add(self, solution: Solution | None) -> None:
        """Seed the pool with a plan known before the first step (e.g. the plan at the first start time)."""
        if solution is not None and solution.success:
            self.plans = self._merge(self.plans + [solution])
            if self.chain_plan is None:
                self.chain_plan = solution

    @staticmethod
    def _dipoles(plan: Solution) -> np.ndarray:
        phase = plan.phase()
        return np.concatenate([phase.controls[n] for n in slew.CONTROL_NAMES]) / slew.MAX_DIPOLE

    def same_branch(self, a: Solution, b: Solution) -> bool:
        ta, tb = slew_time(a), slew_time(b)
        if abs(ta - tb) > self.tolerance * min(ta, tb):
            return False
        if self.dipole_rms is None:
            return True
        return float(np.sqrt(np.mean((self._dipoles(a) - self._dipoles(b)) ** 2))) <= self.dipole_rms

    def _merge(self, plans: list[Solution], keep_order: bool = False) -> list[Solution]:
        """Distinct branches, shortest first (or in the given order), at most ``size``."""
        kept: list[Solution] = []
        for plan in (plans if keep_order else sorted(plans, key=slew_time)):
            if not any(self.same_branch(plan, k) for k in kept):
                kept.append(plan)
        return kept[:self.size]

    def _library_seed(self, t0: float, lag_s: float) -> Solution | None:
        """The flown plan of the earlier start time nearest to ``t0 - lag_s`` (None if none within lag/2)."""
        earlier = [(abs(t - (t0 - lag_s)), plan) for t, plan in self.library if t < t0]
        if not earlier:
            return None
        distance, plan = min(earlier, key=lambda e: e[0])
        return plan if distance <= 0.5 * lag_s else None

    # -- the solves ------------------------------------------------------------------------------------
    def _set_start(self, t0: float) -> None:
        self.realtime.set_start(t0)
        set_slew_window(self.solver, t0)

    def _solve(self, kind: str, t0: float, plan, max_iter: int) -> Solution:
        """``warm``: the chain's warm instance from ``plan`` translated; ``pool``: the pool's warm instance;
        ``cold``: cold IPOPT from ``plan`` (a plan, translated, or a :class:`Guess`)."""
        self._set_start(t0)
        if kind == "warm":
            return self.realtime.warm(t0, plan, max_iter=max_iter)
        if isinstance(plan, Solution) and plan.phases[0].t0 != t0:
            plan = self.realtime.translated(plan, t0)
        if kind == "pool":
            return self.solver.solve(plan, warm=True, max_iter=max_iter, costates=False)
        return self.realtime.solver.solve(plan, warm=False, max_iter=max_iter, costates=False,
                                          max_wall_time=self.explore_budget_s if isinstance(plan, Guess) else None)

    def _polish_to_tolerance(self, t0: float, planned: Solution) -> tuple[Solution, dict]:
        """The flown plan and the polish's record: ``attempted`` (False when the plan already ended SOLVED or
        the option is off), ``polished`` (the polished plan is the one flown), ``attempt`` (1, 2 or 3: which
        attempt gave it; None if none did), ``attempts`` (one record per attempt made: ``status``,
        ``return_status`` (IPOPT's own string), ``iterations``, ``cpu_s``, ``wall_s``, ``slew_change_s``,
        ``accepted``), and over them: ``status``/``return_status`` of the last attempt, ``iterations``/
        ``cpu_s``/``wall_s`` summed, ``slew_change_s`` of the last attempt (polished minus planned slew
        time). Each later attempt (:func:`flown_polish_retry_options`, then :func:`flown_polish_adaptive_options`)
        starts from the same unpolished plan and runs only when the ones before it were not accepted."""
        record = {"attempted": False, "polished": False, "attempt": None, "attempts": [], "status": None,
                  "return_status": None, "iterations": 0, "cpu_s": 0.0, "wall_s": 0.0, "slew_change_s": 0.0}
        if self.flown_polisher is None or planned.status is SolveStatus.SOLVED:
            return planned, record
        flown = planned
        for number, (solver, cap) in enumerate(self._flown_polish_ladder, start=1):
            set_slew_window(solver, t0)
            started = time.process_time()
            polished = solver.solve(planned, warm=True, max_iter=cap, costates=False)
            cpu = time.process_time() - started
            change = slew_time(polished) - slew_time(planned)          # NaN when the polish did not converge
            # Only a KKT point counts, and it must not cost slew time: a polish that slid to a longer
            # neighbouring minimum is not the plan the pool chose.
            accepted = bool(polished.status is SolveStatus.SOLVED
                            and change <= self.polish_flown_slack * slew_time(planned))
            record["attempts"].append({"status": polished.status.value, "return_status": polished.return_status,
                                       "iterations": polished.iterations, "cpu_s": cpu,
                                       "wall_s": polished.solve_time_s, "slew_change_s": float(change),
                                       "accepted": accepted})
            if accepted:
                flown = polished
                record["attempt"] = number
                break
        last = record["attempts"][-1]
        record.update(attempted=True, polished=record["attempt"] is not None, status=last["status"],
                      return_status=last["return_status"], slew_change_s=last["slew_change_s"],
                      iterations=sum(a["iterations"] for a in record["attempts"]),
                      cpu_s=sum(a["cpu_s"] for a in record["attempts"]),
                      wall_s=sum(a["wall_s"] for a in record["attempts"]))
        return flown, record

    def _explorer(self, t0: float):
        """The next explorer of the cycle that has a seed: (label, kind, seed, cap) or None."""
        for _ in range(len(self._cycle)):
            kind, value = self._cycle[self._cursor % len(self._cycle)]
            self._cursor += 1
            if kind == "library":
                seed = self._library_seed(t0, value)
                if seed is not None:
                    return f"library {value:.0f} s", "warm", seed, self.explore_max_iter
            else:
                return f"cold {value:.0f} s", "cold", slew.linear_guess(self.realtime.mesh, t0, value), self.explore_max_iter
        return None

    # -- one start time --------------------------------------------------------------------------------
    def step(self, t0: float) -> tuple[Solution | None, dict]:
        """Track, polish, explore and merge at ``t0``. Returns the shortest plan of this step (None if no
        solve converged: the vehicle flies the last good one) and the figures: ``solves`` (label, iterations,
        wall s, CPU s, slew time s), ``leader_wall_s``/``leader_cpu_s`` (the leader's re-solve: the first
        flyable plan of the step), ``total_wall_s``, ``iterations``, ``branches``, ``source`` (label of the
        solve that gave the flown plan), ``branch_wall_s`` (the tracking re-solves), ``planned`` (the pool's
        choice before the tolerance polish; the returned plan is it or its polished re-solve) and
        ``flown_polish`` (the polish's record, :meth:`_polish_to_tolerance`). The polish is in ``solves`` (as
        ``"flown polish"``) and in the totals; ``source`` names the solve that gave the planned plan."""
        t0 = float(t0)
        if t0 < self.last_t0:
            raise ValueError(f"start time {t0} before the previous one {self.last_t0}: the pool only uses earlier plans")
        solves, converged, kept_failed, carried = [], [], [], []
        source: dict[int, str] = {}

        def take(label, kind, plan, max_iter):
            started = time.process_time()
            solution = self._solve(kind, t0, plan, max_iter)
            solves.append((label, solution.iterations, solution.solve_time_s, time.process_time() - started,
                           slew_time(solution)))
            if solution.success:
                converged.append(solution)
                source[id(solution)] = label
            return solution

        tracked, tracked_from = [], []
        refresh = set(range(len(self.plans)))
        if self.refresh_per_step is not None and len(self.plans) > 1:
            others = sorted(range(1, len(self.plans)), key=lambda r: self.plans[r].phases[0].t0)
            refresh = {0, *others[:self.refresh_per_step]}
        leader_failed = False
        for rank, plan in enumerate(self.plans):
            if rank not in refresh:
                carried.append(plan)             # re-solved at a later step, from this plan of an earlier start
                continue
            tracked_solution = take("track" if rank == 0 else "refresh", "warm", plan, self.track_max_iter)
            tracked.append(tracked_solution)
            tracked_from.append(plan)
            if not tracked_solution.success:
                leader_failed |= rank == 0
                misses = self.misses.get(id(plan), 0) + 1
                if misses < self.patience:
                    kept_failed.append(plan)
                    self.misses[id(plan)] = misses
        tracking = list(solves)
        if self.chain and self.chain_plan is not None:
            # the plain warm chain, kept as a lineage of its own (the merge never replaces it): re-solved
            # from its own previous plan; when the leader or a refreshed branch *is* that plan and its
            # re-solve converged, that solve is the chain's (same instance, same point, same iterates)
            reused = next((s for s, p in zip(tracked, tracked_from) if p is self.chain_plan and s.success), None)
            chained = reused if reused is not None else take("chain", "warm", self.chain_plan, self.chain_max_iter)
            if chained.success:
                self.chain_plan = chained
        if self.plans or converged:
            seed = self.plans[0] if leader_failed or not converged else min(converged, key=slew_time)
            for polisher in self.polishers:
                take(f"polish {polisher}", polisher, seed, self.polish_max_iter)
        if self.explore_every and self.steps % self.explore_every == 0:
            for _ in range(self.explore_per_step):
                explorer = self._explorer(t0)
                if explorer is not None:
                    take(*explorer)
        if self.cold_at_flown and self.last_flown is not None:
            # the problem's own guess (straight line, zero dipoles) with the slew time flown at the previous
            # start time: a cold solve that lands in the basin of that duration
            take("cold flown", "cold", slew.linear_guess(self.realtime.mesh, t0, slew_time(self.last_flown)),
                 self.explore_max_iter)
        self.steps += 1
        self.last_t0 = t0
        planned = min(converged, key=slew_time) if converged else None
        flown, polish = planned, None
        if planned is not None:
            flown, polish = self._polish_to_tolerance(t0, planned)
            if polish["attempted"]:
                solves.append(("flown polish", polish["iterations"], polish["wall_s"], polish["cpu_s"],
                               slew_time(flown) if polish["polished"] else math.nan))
            if polish["polished"] and self.polish_feeds_back:
                converged[next(i for i, c in enumerate(converged) if c is planned)] = flown   # by identity
                source[id(flown)] = source[id(planned)]
        # what the pool keeps for its next steps: the planned plan, or the flown one if the polish feeds back
        best = flown if self.polish_feeds_back else planned
        if converged:
            merged = self._merge(converged)
            merged = self._merge(merged + [p for p in carried if not any(self.same_branch(p, m) for m in merged)],
                                 keep_order=True)
            self.plans = merged + kept_failed[:max(self.size - len(merged), 0)]
            self.misses = {id(p): self.misses.get(id(p), 0) for p in self.plans}
            self.library.append((t0, best))
            self.last_flown = best
        return flown, {"solves": solves, "branch_wall_s": [s[2] for s in tracking],
                      "leader_wall_s": tracking[0][2] if tracking else 0.0,
                      "leader_cpu_s": tracking[0][3] if tracking else 0.0,
                      "total_wall_s": float(sum(s[2] for s in solves)), "iterations": int(sum(s[1] for s in solves)),
                      "branches": len(self.plans), "source": source.get(id(best)) if best is not None else None,
                      "planned": planned, "flown_polish": polish}


def _moved_guess(guess: Guess, t0: float) -> Guess:
    phase = guess.phases["slew"]
    duration = phase.tf - phase.t0
    moved = PhaseGuess(float(t0), float(t0 + duration), phase.states, phase.controls, phase.dual_densities)
    return Guess(guess.mesh, {"slew": moved}, guess.static_parameters, guess.boundary_multipliers)


def real_time_sweep(start_times, realtime: RealTimeSlew | None = None, *, first: Solution | None = None,
                    cold: bool = True, cold_every: int = 1, backward: bool = True, pool: bool = True,
                    pool_options: dict | None = None, cold_budget_s: float | None = 3.0, cold_clock=time.process_time,
                    progress=None) -> SweepResult:
    """Yan's real-time test (Sec. 3.3.4.5) on the segmented NLP, three kinds of solve per start time:

    * ``warm-forward`` — the guidance: each start time re-solved from the previous start time's plan
      (the last converged one if a re-solve failed), beginning from ``first`` (e.g. the benchmark optimum)
      or from a cold multi-start at the first start time with iteration caps only (not the cold kind's
      budget: the seed must not depend on the machine's load);
    * ``cold`` — :meth:`RealTimeSlew.cold` at every (``cold_every``-th) start time, from nothing;
    * ``warm-backward`` — a chain from the cold solve at the last start time (iteration caps only) back to
      the first;
    * ``warm-pool`` — the guidance with a :class:`BranchPool` (``pool_options``) from the same seed as
      ``warm-forward``, stepped forward only; its time is the whole step (every solve of the step); the
      tracking re-solves are in ``SweepResult.branch_solve_times`` and each step's figures (leader re-solve,
      solves, source of the flown plan) in ``SweepResult.pool_steps``.

    The cold budget is measured on ``cold_clock`` (CPU by default: the reference does not depend on the
    machine's load). Each kind is classified against the others (:class:`SweepResult`)."""
    realtime = realtime or RealTimeSlew()
    start_times = np.asarray(start_times, float)
    result = SweepResult(start_times)
    n = start_times.size

    def record(t0, kind, solution, wall, cpu, iterations=None):
        result.records.append(SweepRecord(float(t0), kind, slew_time(solution) if solution is not None else math.nan,
                                          solution is not None and solution.success,
                                          solution.iterations if iterations is None else iterations, wall, cpu,
                                          solution.status.value if solution is not None else "NONE"))

    colds = {}
    if cold:
        for i, t0 in enumerate(start_times):
            if i % cold_every and i != n - 1:
                continue
            c0 = time.process_time()
            solution, info = realtime.cold(t0, budget_s=cold_budget_s, clock=cold_clock)
            record(t0, "cold", solution, info["wall_s"], time.process_time() - c0, info["iterations"])
            colds[i] = solution
            if progress and len(colds) % 20 == 0:
                progress(f"cold {len(colds)} (start {i + 1}/{n})")

    def chain(order, seed, kind):
        previous = seed
        for count, i in enumerate(order):
            c0 = time.process_time()
            solution = realtime.warm(start_times[i], previous)
            record(start_times[i], kind, solution, solution.solve_time_s, time.process_time() - c0)
            if solution.success:
                previous = solution
            if progress and (count + 1) % 50 == 0:
                progress(f"{kind} {count + 1}/{len(order)}")

    # The seeds of the chains and of the pool are cold plans with iteration caps only: a cold kind cut by its
    # budget (CPU time, which still stretches under load) must not change what the guidance starts from.
    def capped_cold(i):
        if cold and cold_budget_s is None and colds.get(i) is not None:
            return colds[i]
        return realtime.cold(start_times[i], budget_s=None)[0]

    seed = first
    if seed is None:
        seed = capped_cold(0)
    if seed is not None:
        chain(range(n), seed, "warm-forward")
    if seed is not None and pool:
        branches = BranchPool(realtime, **(pool_options or {}))
        branches.add(seed)
        for i, t0 in enumerate(start_times):
            c0 = time.process_time()
            solution, info = branches.step(t0)
            cpu = time.process_time() - c0
            record(t0, "warm-pool", solution, info["total_wall_s"], cpu, info["iterations"])
            result.branch_solve_times.extend(info["branch_wall_s"])
            planned, polish = info["planned"], info["flown_polish"] or {}
            result.pool_steps.append({"start_s": float(t0), "cpu_s": cpu, "leader_cpu_s": info["leader_cpu_s"],
                                      "leader_wall_s": info["leader_wall_s"], "solves": len(info["solves"]),
                                      "branches": info["branches"], "source": info["source"],
                                      "planned_status": planned.status.value if planned is not None else "NONE",
                                      "planned_slew_time_s": slew_time(planned) if planned is not None else math.nan,
                                      "flown_status": solution.status.value if solution is not None else "NONE",
                                      "polish_attempted": bool(polish.get("attempted", False)),
                                      "polished": bool(polish.get("polished", False)),
                                      "polish_status": polish.get("status"),
                                      "polish_iterations": int(polish.get("iterations", 0)),
                                      "polish_cpu_s": float(polish.get("cpu_s", 0.0)),
                                      "polish_slew_change_s": float(polish.get("slew_change_s", 0.0)),
                                      "polish_return_status": polish.get("return_status"),
                                      "polish_attempt": polish.get("attempt"),
                                      "polish_attempts": [{k: a[k] for k in ("status", "return_status", "iterations",
                                                                             "cpu_s", "accepted")}
                                                          for a in polish.get("attempts", [])]})
            if progress and (i + 1) % 50 == 0:
                progress(f"warm-pool {i + 1}/{n} ({info['branches']} branches)")
    if backward:
        last = capped_cold(n - 1)
        if last is not None:
            chain(range(n - 1, -1, -1), last, "warm-backward")
    return result


__all__ = ["SlewStudy", "SweepResult", "SweepRecord", "translated_guess", "slew_structure", "orbit_start_times",
           "field_maximum_time", "RealTimeSlew", "real_time_sweep", "slew_time", "real_time_solver_options",
           "real_time_warm_options", "pool_warm_options", "flown_polish_options", "flown_polish_retry_options",
           "flown_polish_adaptive_options", "COLD_DURATIONS_S", "BranchPool", "set_slew_window"]
