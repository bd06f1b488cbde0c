"""A phase: a time interval with its own states, controls, dynamics, path constraints and running cost.

A phase is written the way the equation sheet reads::

    ascent = Phase("ascent", t0=0.0, tf=Free(0.05, 1.0, guess=0.2), time_units="sqrt(h0/g0)")
    ascent.add_state("h", units="h0", lower=1.0, initial=1.0)
    ascent.add_control("T", units="m0 g0", lower=0.0, upper=3.5)

    @ascent.dynamics
    def goddard(t, x, u, p):
        return {"h": x.v, "v": (u.T - drag(x)) / x.m - 1 / x.h**2, "m": -u.T / C}

The callables receive CasADi expressions in **physical units** through :class:`Values` namespaces
(``x.h``, ``u.T``, ``p.name``); scaling is applied by the transcription, never by the user.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

from ps_guidance.ocp.variables import INF, Control, Endpoint, Free, State


class Values:
    """Read-only namespace over named CasADi expressions: ``v.h`` or ``v["h"]``."""

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[str, object]):
        object.__setattr__(self, "_items", dict(items))

    def __getattr__(self, name: str):
        try:
            return self._items[name]
        except KeyError:
            raise AttributeError(f"no variable named {name!r}; known: {sorted(self._items)}") from None

    def __getitem__(self, name: str):
        return self._items[name]

    def __setattr__(self, name, value):
        raise AttributeError("Values is read-only")

    def __iter__(self):
        return iter(self._items)

    def __contains__(self, name: str) -> bool:
        return name in self._items

    def items(self):
        return self._items.items()

    def __repr__(self) -> str:
        return f"Values({', '.join(self._items)})"


#: f(t, x, u, p) -> {state name: derivative expression}
DynamicsFunction = Callable[[object, Values, Values, Values], Mapping[str, object]]
#: g(t, x, u, p) -> expression
PathFunction = Callable[[object, Values, Values, Values], object]


@dataclass(frozen=True)
class PathConstraint:
    """lower <= g(t, x, u, p) <= upper at every node of the phase. ``scale`` divides g in the NLP
    (default: the largest finite |bound|, else 1)."""

    name: str
    function: PathFunction
    lower: float = -INF
    upper: float = INF
    scale: float | None = None
    units: str = "-"

    def resolved_scale(self) -> float:
        magnitudes = [abs(b) for b in (self.lower, self.upper) if math.isfinite(b) and b != 0.0]
        return self.scale if self.scale is not None else (max(magnitudes) if magnitudes else 1.0)


@dataclass(frozen=True)
class SecondOrderPair:
    """Declares ``d(position)/dt = velocity`` so the D² method (Rea Ch. 5.1) can drop ``velocity``
    from the decision vector and impose D_NN² position = acceleration instead."""

    position: str
    velocity: str


class Phase:
    """A phase of an optimal control problem (see module docstring).

    Parameters
    ----------
    name : identifier used by boundary constraints, links and the solution.
    t0, tf : a float fixes the time; :class:`Free` gives bounds and a guess. Both are always NLP
        variables (a fixed one has equal bounds), so a real-time engine can move them between solves.
    time_units : label for the time axis.
    time_scale : scale of t0 and tf in the NLP (default: largest finite |bound| or guess, else 1).
    min_duration : tf - t0 >= min_duration when either time is free (default 1e-6·time_scale),
        keeping the time map 2/(tf - t0) finite (Rea's ε in τf - τs > ε).
    """

    def __init__(
        self,
        name: str,
        *,
        t0: float | Free = 0.0,
        tf: float | Free,
        time_units: str = "s",
        time_scale: float | None = None,
        min_duration: float | None = None,
        description: str = "",
    ):
        if not name.isidentifier():
            raise ValueError(f"phase name {name!r} must be a Python identifier")
        self.name = name
        self.t0 = t0
        self.tf = tf
        self.time_units = time_units
        self.time_scale = time_scale
        self.min_duration = min_duration
        self.description = description
        self.states: list[State] = []
        self.controls: list[Control] = []
        self.path_constraints: list[PathConstraint] = []
        self.second_order_pairs: list[SecondOrderPair] = []
        self.monotonic_states: list[tuple[str, str]] = []
        self.dynamics_function: DynamicsFunction | None = None
        self.lagrange_function: PathFunction | None = None

    # -- declarations -------------------------------------------------------------------------
    def add_state(self, name: str, *, units: str = "-", lower: float = -INF, upper: float = INF,
                  initial: Endpoint = None, final: Endpoint = None, scale: float | None = None,
                  shift: float = 0.0, guess: float | tuple | None = None, description: str = "") -> State:
        self._check_new_name(name)
        state = State(name=name, units=units, lower=lower, upper=upper, scale=scale, shift=shift,
                      guess=guess, description=description, initial=initial, final=final)
        self.states.append(state)
        return state

    def add_control(self, name: str, *, units: str = "-", lower: float = -INF, upper: float = INF,
                    initial: Endpoint = None, scale: float | None = None, shift: float = 0.0,
                    guess: float | tuple | None = None, description: str = "") -> Control:
        self._check_new_name(name)
        control = Control(name=name, units=units, lower=lower, upper=upper, scale=scale, shift=shift,
                          guess=guess, description=description, initial=initial)
        self.controls.append(control)
        return control

    def dynamics(self, function: DynamicsFunction) -> DynamicsFunction:
        """Set the dynamics ẋ = f(t, x, u, p); usable as a decorator. Must return every state."""
        self.dynamics_function = function
        return function

    def lagrange(self, function: PathFunction) -> PathFunction:
        """Set the running cost L(t, x, u, p), integrated over the phase; usable as a decorator."""
        self.lagrange_function = function
        return function

    def add_path_constraint(self, name: str, function: PathFunction, *, lower: float = -INF,
                            upper: float = INF, scale: float | None = None, units: str = "-") -> PathConstraint:
        if any(c.name == name for c in self.path_constraints):
            raise ValueError(f"phase {self.name}: duplicate path constraint {name!r}")
        constraint = PathConstraint(name, function, lower, upper, scale, units)
        self.path_constraints.append(constraint)
        return constraint

    def declare_second_order(self, position: str, velocity: str) -> None:
        """State that ``d(position)/dt == velocity`` (the dynamics must say exactly that), which
        enables the D² transcription for this pair."""
        for needed in (position, velocity):
            if needed not in self.state_names:
                raise ValueError(f"phase {self.name}: unknown state {needed!r}")
        self.second_order_pairs.append(SecondOrderPair(position, velocity))

    def add_monotonic_constraint(self, state: str, direction: str = "decreasing") -> None:
        """x_{i+1} - x_i <= 0 ("decreasing") or >= 0 ("increasing") between consecutive nodes.

        Why: with few nodes the interpolating polynomial can rise between nodes while ẋ < 0 holds at
        them, e.g. a mass that grows; Rea adds exactly this for the mass (eq. 6.26)."""
        if state not in self.state_names:
            raise ValueError(f"phase {self.name}: unknown state {state!r}")
        if direction not in ("decreasing", "increasing"):
            raise ValueError("direction must be 'decreasing' or 'increasing'")
        self.monotonic_states.append((state, direction))

    # -- queries ------------------------------------------------------------------------------
    @property
    def state_names(self) -> list[str]:
        return [s.name for s in self.states]

    @property
    def control_names(self) -> list[str]:
        return [c.name for c in self.controls]

    def state(self, name: str) -> State:
        return next(s for s in self.states if s.name == name)

    def control(self, name: str) -> Control:
        return next(c for c in self.controls if c.name == name)

    def _check_new_name(self, name: str) -> None:
        if name in self.state_names or name in self.control_names:
            raise ValueError(f"phase {self.name}: duplicate variable {name!r}")

    def __repr__(self) -> str:
        return f"Phase({self.name!r}, states={self.state_names}, controls={self.control_names})"
