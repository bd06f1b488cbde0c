"""Named variables of an optimal control problem: states, controls, parameters, with units and scales.

Scaling convention used everywhere: a physical value ``x`` is carried in the NLP as the scaled value
``x̃ = (x - shift) / scale``. Declared ``scale`` wins; otherwise :func:`default_scale` picks one from the
bounds (and the guess), so that problems in metres, kilograms and newtons present O(1) numbers to IPOPT.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Union

INF = math.inf


@dataclass(frozen=True)
class Free:
    """A bounded free value (a time, an endpoint): lower <= value <= upper, with an optional guess."""

    lower: float = -INF
    upper: float = INF
    guess: float | None = None

    def __post_init__(self) -> None:
        if self.lower > self.upper:
            raise ValueError(f"Free({self.lower}, {self.upper}): lower bound above upper bound")


#: A boundary specification: a float fixes the value, ``(lower, upper)`` or :class:`Free` bounds it,
#: ``None`` leaves it free within the variable's own bounds.
Endpoint = Union[float, tuple, Free, None]


def endpoint_bounds(spec: Endpoint) -> tuple[float, float] | None:
    """(lower, upper) for a boundary specification, or ``None`` when it adds nothing."""
    if spec is None:
        return None
    if isinstance(spec, Free):
        return (spec.lower, spec.upper)
    if isinstance(spec, tuple):
        lower, upper = spec
        return (-INF if lower is None else float(lower), INF if upper is None else float(upper))
    value = float(spec)
    return (value, value)


def endpoint_guess(spec: Endpoint) -> float | None:
    """The value a boundary specification suggests as an initial guess (fixed value, or Free.guess)."""
    if spec is None:
        return None
    if isinstance(spec, Free):
        if spec.guess is not None:
            return spec.guess
        finite = [b for b in (spec.lower, spec.upper) if math.isfinite(b)]
        return sum(finite) / len(finite) if len(finite) == 2 else None
    if isinstance(spec, tuple):
        lower, upper = endpoint_bounds(spec)
        return 0.5 * (lower + upper) if math.isfinite(lower) and math.isfinite(upper) else None
    return float(spec)


def default_scale(lower: float, upper: float, guesses: tuple[float, ...] = ()) -> float:
    """Automatic scale: the largest finite magnitude among the bounds and guesses, or 1.

    Why magnitude and not range: states such as a mass in [0.6, 1] or an altitude that starts at the
    bound are best seen by the solver as O(1) numbers; a range-based scale would blow up tiny
    variations (a range of zero for fixed values).
    """
    magnitudes = [abs(v) for v in (lower, upper, *guesses) if v is not None and math.isfinite(v)]
    magnitudes = [m for m in magnitudes if m > 0.0]
    return max(magnitudes) if magnitudes else 1.0


@dataclass(frozen=True)
class Variable:
    """A named scalar decision variable with units, bounds and scaling.

    ``guess``: a constant, or ``(start, end)`` for a linear guess across the phase.
    """

    name: str
    units: str = "-"
    lower: float = -INF
    upper: float = INF
    scale: float | None = None
    shift: float = 0.0
    guess: float | tuple | None = None
    description: str = ""

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"variable name {self.name!r} must be a Python identifier")
        if self.lower > self.upper:
            raise ValueError(f"{self.name}: lower bound {self.lower} above upper bound {self.upper}")
        if self.scale is not None and not self.scale > 0.0:
            raise ValueError(f"{self.name}: scale must be positive")

    def guess_values(self) -> tuple[float, ...]:
        if self.guess is None:
            return ()
        if isinstance(self.guess, tuple):
            return tuple(float(g) for g in self.guess)
        return (float(self.guess),)


@dataclass(frozen=True)
class State(Variable):
    """A state: bounds hold at every node; ``initial``/``final`` add boundary values at t0/tf."""

    initial: Endpoint = None
    final: Endpoint = None

    def resolved_scale(self) -> float:
        if self.scale is not None:
            return self.scale
        extra = tuple(g for g in (endpoint_guess(self.initial), endpoint_guess(self.final)) if g is not None)
        return default_scale(self.lower - self.shift, self.upper - self.shift,
                             tuple(v - self.shift for v in self.guess_values() + extra))

    def default_guess(self) -> tuple[float, float]:
        """(start, end) guess: declared guess, else the boundary values, else the mid-bound point."""
        if isinstance(self.guess, tuple):
            return (float(self.guess[0]), float(self.guess[1]))
        if self.guess is not None:
            return (float(self.guess), float(self.guess))
        start, end = endpoint_guess(self.initial), endpoint_guess(self.final)
        fallback = _mid_or_clip(self.lower, self.upper)
        start = fallback if start is None else start
        end = start if end is None else end
        return (start, end)


@dataclass(frozen=True)
class Control(Variable):
    """A control, bounded at every node; ``initial`` optionally fixes or bounds its first node value
    (Rea Chs. 4–6 fix the lift-off controls by equal bounds at node 1, eq. 6.51)."""

    initial: Endpoint = None

    def resolved_scale(self) -> float:
        if self.scale is not None:
            return self.scale
        return default_scale(self.lower - self.shift, self.upper - self.shift,
                             tuple(v - self.shift for v in self.guess_values()))

    def default_guess(self) -> tuple[float, float]:
        if isinstance(self.guess, tuple):
            return (float(self.guess[0]), float(self.guess[1]))
        if self.guess is not None:
            return (float(self.guess), float(self.guess))
        value = _mid_or_clip(self.lower, self.upper)
        start = endpoint_guess(self.initial)
        return (value if start is None else start, value)


@dataclass(frozen=True)
class StaticParameter(Variable):
    """A constant-in-time decision variable optimised with the trajectory (e.g. a design mass)."""

    def resolved_scale(self) -> float:
        if self.scale is not None:
            return self.scale
        return default_scale(self.lower - self.shift, self.upper - self.shift,
                             tuple(v - self.shift for v in self.guess_values()))

    def default_guess(self) -> float:
        return float(self.guess) if self.guess is not None else _mid_or_clip(self.lower, self.upper)


@dataclass(frozen=True)
class RuntimeParameter:
    """A value fixed during one solve but changeable between solves without rebuilding
    (a target altitude, a wind estimate). Enters the NLP as a CasADi parameter."""

    name: str
    value: float
    units: str = "-"
    description: str = ""


def _mid_or_clip(lower: float, upper: float) -> float:
    """Midpoint of finite bounds; else 0 clipped into the bounds."""
    if math.isfinite(lower) and math.isfinite(upper):
        return 0.5 * (lower + upper)
    return min(max(0.0, lower), upper)
