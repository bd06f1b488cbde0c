"""Named benchmark problems. Each module has ``setup(...) -> Problem`` and its reference value with
units and source; :data:`REGISTRY` maps names to entries so the CLI, tests and benches share them.

Optional module hooks for problems that do not converge from the problem's own (linear) guess, used by
:meth:`ProblemEntry.solve` and therefore by ``ps-guidance solve``:

* ``cold_start(points, *, segments, second_order, continuous_controls)`` -> object with ``.solver``
  and ``.solution`` (e.g. :class:`ps_guidance.problems.rea.guess.ColdStart`): the module solves itself
  from nothing (a guess plus a bootstrap/continuation); ``points`` is N or {phase: N};
* ``initial_guess(problem, mesh)`` -> :class:`ps_guidance.solve.Guess`: the first-solve guess.

``cold_start`` wins when both exist."""
from __future__ import annotations

import importlib
from dataclasses import dataclass

from ps_guidance.ocp import Problem
from ps_guidance.transcription import Mesh, PhaseMesh, TranscriptionOptions


@dataclass(frozen=True)
class ProblemEntry:
    """A registered problem: module path, default mesh and transcription options, reference value.

    ``default_points`` is N (LGL points, thesis convention) per segment: one int for every phase or a
    {phase: N} mapping.
    """

    name: str
    module: str
    default_points: int | tuple = 20
    default_segments: int = 1
    continuous_controls: bool = True
    second_order: bool = False

    def mesh(self, problem: Problem, points: int | None = None, segments: int | None = None) -> Mesh:
        """Default mesh, or ``segments`` × ``points`` per phase when given."""
        segments = segments or self.default_segments
        if points is not None:
            return Mesh.uniform(problem, points, segments)
        per_phase = dict(self.default_points) if isinstance(self.default_points, tuple) else {}
        return Mesh(tuple((p.name, PhaseMesh.uniform(per_phase.get(p.name, self.default_points
                                                                  if isinstance(self.default_points, int) else 20),
                                                    segments)) for p in problem.phases))

    def transcription_options(self, **overrides) -> TranscriptionOptions:
        values = dict(continuous_controls=self.continuous_controls, second_order=self.second_order)
        values.update(overrides)
        return TranscriptionOptions(**values)

    def load(self):
        return importlib.import_module(self.module)

    def solve(self, points: int | None = None, segments: int | None = None, *, second_order: bool | None = None,
              solver_options=None):
        """Solve from nothing with the module's hooks (module docstring): returns ``(solver, solution)``.

        ``points``/``segments`` as in :meth:`mesh`; ``second_order`` defaults to the entry's."""
        from ps_guidance.solve import Solver
        from ps_guidance.transcription import transcribe

        module = self.load()
        second_order = self.second_order if second_order is None else bool(second_order)
        hook = getattr(module, "cold_start", None)
        if callable(hook):
            if points is None:
                points = dict(self.default_points) if isinstance(self.default_points, tuple) else self.default_points
            result = hook(points, segments=segments or self.default_segments, second_order=second_order,
                          continuous_controls=self.continuous_controls)
            return result.solver, result.solution
        problem = self.setup()
        mesh = self.mesh(problem, points, segments)
        solver = Solver(transcribe(problem, mesh, self.transcription_options(second_order=second_order)),
                        solver_options)
        first_guess = getattr(module, "initial_guess", None)
        return solver, solver.solve(first_guess(problem, mesh) if callable(first_guess) else None)

    def setup(self, **kwargs) -> Problem:
        return self.load().setup(**kwargs)

    @property
    def description(self) -> str:
        return self.load().DESCRIPTION

    @property
    def reference(self) -> tuple[float | None, str, str]:
        """(value, units, source) of the published or analytic optimum, if any."""
        module = self.load()
        return (getattr(module, "REFERENCE_VALUE", None), getattr(module, "REFERENCE_UNITS", "-"),
                getattr(module, "REFERENCE_SOURCE", ""))


REGISTRY: dict[str, ProblemEntry] = {entry.name: entry for entry in (
    ProblemEntry("double_integrator", "ps_guidance.problems.double_integrator", 10, 2, continuous_controls=False),
    ProblemEntry("brachistochrone", "ps_guidance.problems.brachistochrone", 20),
    ProblemEntry("bryson_denham", "ps_guidance.problems.bryson_denham", 20, 3),
    ProblemEntry("goddard_cops", "ps_guidance.problems.goddard_cops", 40),
    ProblemEntry("orbit_raising", "ps_guidance.problems.orbit_raising", 20, 4),
    ProblemEntry("costate_test", "ps_guidance.problems.costate_test", 20),
    ProblemEntry("garg_costate", "ps_guidance.problems.garg_costate", 20),
    ProblemEntry("goddard_two_stage", "ps_guidance.problems.goddard_two_stage", (("stage1", 20), ("stage2", 30))),
)}


def get(name: str) -> ProblemEntry:
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown problem {name!r}; known: {', '.join(sorted(REGISTRY))}") from None


def names() -> list[str]:
    return list(REGISTRY)


__all__ = ["REGISTRY", "ProblemEntry", "get", "names"]


# Rea (2001) launch problems live in their own package (docs/rea_problems.md); merged here so that
# the CLI, tests and benches see one registry. Imported last: it imports ProblemEntry from this module.
from ps_guidance.problems.rea import REA_ENTRIES as _REA_ENTRIES  # noqa: E402
from ps_guidance.problems.yan import YAN_ENTRIES as _YAN_ENTRIES  # noqa: E402

for _entry in (*_REA_ENTRIES, *_YAN_ENTRIES):
    REGISTRY.setdefault(_entry.name, _entry)
