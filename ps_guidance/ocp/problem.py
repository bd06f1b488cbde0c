"""The optimal control problem: phases, objective with its sense, boundary constraints, phase links,
static parameters (optimised) and runtime parameters (set per solve).

Objective (Bolza):  J = Φ(endpoints, p) + Σ_phases ∫ L(t, x, u, p) dt, minimised or maximised as
``sense`` says. The solver always minimises ``sign·J`` (sign = -1 for "maximize") and reports J itself.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from ps_guidance.ocp.phase import Phase, Values
from ps_guidance.ocp.variables import INF, Free, RuntimeParameter, StaticParameter


class PhaseEndpoints:
    """What a boundary function sees of one phase: ``t0``, ``tf``, ``initial.<state>``, ``final.<state>``."""

    def __init__(self, t0, tf, initial: Values, final: Values):
        self.t0, self.tf, self.initial, self.final = t0, tf, initial, final


class Endpoints:
    """Argument of Mayer and boundary-constraint functions.

    ``ev["stage2"].final.h``, ``ev["stage1"].tf``, ``ev.p.target``. For a single-phase problem the
    phase may be omitted: ``ev.final.h``, ``ev.tf``.
    """

    def __init__(self, phases: Mapping[str, PhaseEndpoints], parameters: Values):
        self._phases = dict(phases)
        self.p = parameters

    def __getitem__(self, phase_name: str) -> PhaseEndpoints:
        return self._phases[phase_name]

    def _only(self) -> PhaseEndpoints:
        if len(self._phases) != 1:
            raise AttributeError("multi-phase problem: name the phase, e.g. ev['stage2'].final")
        return next(iter(self._phases.values()))

    initial = property(lambda self: self._only().initial)
    final = property(lambda self: self._only().final)
    t0 = property(lambda self: self._only().t0)
    tf = property(lambda self: self._only().tf)


EndpointFunction = Callable[[Endpoints], object]


@dataclass(frozen=True)
class BoundaryConstraint:
    """lower <= ψ(endpoints, p) <= upper; scaled by ``scale`` (default largest finite |bound|, else 1)."""

    name: str
    function: EndpointFunction
    lower: float = -INF
    upper: float = INF
    scale: float | None = None

    def resolved_scale(self) -> float:
        magnitudes = [abs(b) for b in (self.lower, self.upper) if math.isfinite(b) and b != 0.0]
        return self.scale if self.scale is not None else (max(magnitudes) if magnitudes else 1.0)


@dataclass(frozen=True)
class PhaseLink:
    """Knot between the end of ``first`` and the start of ``second``.

    * ``continuous``: states equal across the knot (soft knot).
    * ``jumps``: name -> (lower, upper) bounds on x_second(t0) - x_first(tf) (hard knot, e.g. the
      mass dropped at staging; ``(-inf, 0)`` is Rea's eq. 3.73).
    * ``time_gap``: bounds on t0_second - tf_first; (0, 0) means the phases abut (default).
    """

    first: str
    second: str
    continuous: tuple[str, ...]
    jumps: tuple[tuple[str, float, float], ...] = ()
    time_gap: tuple[float, float] = (0.0, 0.0)


@dataclass
class Problem:
    """A multi-phase optimal control problem (see module docstring)."""

    name: str
    sense: str = "minimize"
    description: str = ""
    objective_scale: float | None = None
    objective_units: str = "-"
    phases: list[Phase] = field(default_factory=list)
    static_parameters: list[StaticParameter] = field(default_factory=list)
    runtime_parameters: list[RuntimeParameter] = field(default_factory=list)
    boundary_constraints: list[BoundaryConstraint] = field(default_factory=list)
    links: list[PhaseLink] = field(default_factory=list)
    mayer_function: EndpointFunction | None = None

    def __post_init__(self) -> None:
        if self.sense not in ("minimize", "maximize"):
            raise ValueError(f"sense must be 'minimize' or 'maximize', not {self.sense!r}")

    @property
    def sign(self) -> float:
        """+1 to minimise J, -1 to maximise it; the NLP minimises sign·J."""
        return 1.0 if self.sense == "minimize" else -1.0

    # -- building -----------------------------------------------------------------------------
    def add_phase(self, phase: Phase) -> Phase:
        if phase.name in self.phase_names:
            raise ValueError(f"duplicate phase {phase.name!r}")
        self.phases.append(phase)
        return phase

    def add_static_parameter(self, name: str, *, units: str = "-", lower: float = -INF, upper: float = INF,
                             scale: float | None = None, guess: float | None = None,
                             description: str = "") -> StaticParameter:
        self._check_parameter_name(name)
        parameter = StaticParameter(name=name, units=units, lower=lower, upper=upper, scale=scale,
                                    guess=guess, description=description)
        self.static_parameters.append(parameter)
        return parameter

    def add_runtime_parameter(self, name: str, value: float, *, units: str = "-",
                              description: str = "") -> RuntimeParameter:
        self._check_parameter_name(name)
        parameter = RuntimeParameter(name, float(value), units, description)
        self.runtime_parameters.append(parameter)
        return parameter

    def mayer(self, function: EndpointFunction) -> EndpointFunction:
        """Set the end-point cost Φ(endpoints, p); usable as a decorator."""
        self.mayer_function = function
        return function

    def add_boundary_constraint(self, name: str, function: EndpointFunction, *, lower: float = -INF,
                                upper: float = INF, equals: float | None = None,
                                scale: float | None = None) -> BoundaryConstraint:
        if equals is not None:
            lower = upper = float(equals)
        if any(c.name == name for c in self.boundary_constraints):
            raise ValueError(f"duplicate boundary constraint {name!r}")
        constraint = BoundaryConstraint(name, function, lower, upper, scale)
        self.boundary_constraints.append(constraint)
        return constraint

    def link(self, first: str, second: str, *, continuous: Sequence[str] | None = None,
             jumps: Mapping[str, tuple[float, float] | Free] | None = None,
             time_gap: tuple[float, float] = (0.0, 0.0)) -> PhaseLink:
        """Join ``first``'s end to ``second``'s start. By default every state the two phases share
        and that is not listed in ``jumps`` is continuous."""
        phase_a, phase_b = self.phase(first), self.phase(second)
        jumps = dict(jumps or {})
        if continuous is None:
            continuous = [n for n in phase_a.state_names if n in phase_b.state_names and n not in jumps]
        for name in list(continuous) + list(jumps):
            if name not in phase_a.state_names or name not in phase_b.state_names:
                raise ValueError(f"link {first}->{second}: state {name!r} missing in one of the phases")
        jump_bounds = tuple(
            (name, (b.lower, b.upper) if isinstance(b, Free) else (float(b[0]), float(b[1])))
            for name, b in jumps.items()
        )
        link = PhaseLink(first, second, tuple(continuous),
                         tuple((n, lo, hi) for n, (lo, hi) in jump_bounds), tuple(time_gap))
        self.links.append(link)
        return link

    # -- queries ------------------------------------------------------------------------------
    @property
    def phase_names(self) -> list[str]:
        return [p.name for p in self.phases]

    def phase(self, name: str) -> Phase:
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(f"no phase {name!r}; phases: {self.phase_names}")

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.static_parameters] + [p.name for p in self.runtime_parameters]

    def _check_parameter_name(self, name: str) -> None:
        if not name.isidentifier() or name in self.parameter_names:
            raise ValueError(f"parameter name {name!r} is invalid or already used")
