"""A plan being flown: an immutable object that turns mission time into a command.

Built once per successful solve (in the engine's worker thread) and then only read, so ``command(t)``
needs no lock: the engine swaps plans by assigning one reference.

Commands between nodes:

* thrust: ``"lgl"`` — the plan's own interpolant (the LGL polynomial of each segment, what the
  collocation actually represents); ``"spline"`` — a cubic spline through the nodal values (Rea §8.1).
  Either is clipped to [0, T_max].
* attitude: ``"quaternion"`` — sign-continuous component spline, normalised (ours);
  ``"euler"`` — 3-2-1 Euler-angle splines (Rea §8.1). See :mod:`.attitude_interp`.
* coasts: where the plan's thrust stays below ``coast_threshold`` · T_max the command is zero thrust,
  status COAST, and the attitude slews smoothly from the burnout attitude to the next ignition attitude
  (or holds it when the plan ends in the coast).
* cutoff: at and after ``cutoff_time`` thrust is zero, status CUTOFF, attitude held.
* throttle: a fallback plan may carry ``throttle = (scale, t_from)``: from ``t_from`` on the thrust is
  scaled by ``scale`` (the engine's q-limiting fallback; see ``GuidanceEngine._fallback``).
* engine-off move (:meth:`ActivePlan.with_engine_off`): the coast that the plan starts at ``planned`` starts at
  ``actual`` instead. Earlier: the engine is off from ``actual`` (the coast's slew starts from the attitude
  there). Later: the last burn command before ``planned`` (thrust and attitude) is held until ``actual``. The
  adapter's cut-off on a measured condition (the coast guidance's apogee cut-off) flies through this.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from scipy.interpolate import CubicSpline

from ps_guidance.lgl import barycentric_matrix, lgl_basis

from .attitude_interp import EulerSpline, QuaternionSpline, smooth_slew
from .types import Command, CommandStatus, PlanSnapshot


class PiecewiseLglInterpolant:
    """One control of a (multi-phase, multi-segment) solution as its LGL polynomials, precomputed for cheap
    scalar and vector evaluation (the plan's own interpolant, without building a dict of every variable).
    Right-continuous at knots, clamped to the plan's span. A **gap** between two phases (an exact Kepler
    coast has no nodes) and, with ``start`` before the first node, the time from ``start`` to it (a plan
    that begins with a coast) are unpowered arcs: the value there is ``gap_value`` (0), never an
    extrapolated polynomial."""

    def __init__(self, solution, name: str, *, start: float | None = None, gap_value: float = 0.0):
        starts, ends, nodes, bary, values = [], [], [], [], []
        for phase in solution.phases:
            for seg in phase.segments:
                basis = lgl_basis(seg.n_points)
                starts.append(seg.t_start)
                ends.append(seg.t_end)
                nodes.append(basis.nodes)
                bary.append(basis.barycentric)
                values.append(np.asarray(phase.controls[name][seg.start:seg.stop], dtype=float))
        self._starts, self._ends = np.array(starts), np.array(ends)
        self._starts_list = [float(v) for v in starts]
        self._nodes, self._bary, self._values = nodes, bary, values
        self._gap_value = float(gap_value)
        self._span_start = float(self._starts[0]) if start is None else min(float(start), float(self._starts[0]))

    @property
    def knots(self) -> np.ndarray:
        """Segment and phase boundaries (where a command may jump), sorted."""
        return np.unique(np.concatenate([self._starts, self._ends, [self._span_start]]))

    def __call__(self, t):
        if isinstance(t, float):
            return np.array([self._at(t)])
        t = np.atleast_1d(np.asarray(t, dtype=float))
        t = np.clip(t, self._span_start, self._ends[-1])
        which = np.clip(np.searchsorted(self._starts, t, side="right") - 1, 0, len(self._starts) - 1)
        gap = (t > self._ends[which] + 1e-9) | (t < self._starts[0] - 1e-9)
        out = np.full(t.size, self._gap_value)
        for k in np.unique(which[~gap]):
            mask = (which == k) & ~gap
            span = self._ends[k] - self._starts[k]
            tau = 2.0 * (t[mask] - self._starts[k]) / span - 1.0 if span > 0 else np.zeros(int(mask.sum()))
            out[mask] = barycentric_matrix(self._nodes[k], tau, self._bary[k]) @ self._values[k]
        return out

    def _at(self, t: float) -> float:
        """The value at one time: what ``__call__`` computes, without its masks (the engine's predictions
        evaluate one time at a time, some 10^4 times a flight)."""
        t = min(max(t, self._span_start), float(self._ends[-1]))
        k = min(max(bisect.bisect_right(self._starts_list, t) - 1, 0), len(self._starts_list) - 1)
        if t > self._ends[k] + 1e-9 or t < self._starts[0] - 1e-9:
            return self._gap_value
        span = self._ends[k] - self._starts[k]
        tau = 2.0 * (t - self._starts[k]) / span - 1.0 if span > 0 else 0.0
        # barycentric_matrix's arithmetic for one point, in the same (1, n) shapes (the same rounding)
        difference = tau - self._nodes[k]
        exact = np.flatnonzero(difference == 0.0)
        if exact.size:
            return float(self._values[k][exact[0]])
        terms = (self._bary[k] / difference)[None, :]
        return float(((terms / terms.sum(axis=1, keepdims=True)) @ self._values[k])[0])


@dataclass(frozen=True, eq=False)
class Coast:
    start: float
    end: float
    attitude_start: np.ndarray
    attitude_end: np.ndarray


def find_coasts(thrust: Callable[[float], float], attitude: Callable[[float], np.ndarray], t0: float, t1: float,
                threshold: float, samples: int = 600, knots=()) -> tuple[Coast, ...]:
    """Intervals of [t0, t1] where the thrust interpolant is below ``threshold`` (sampled densely, plus each
    side of every ``knot``: an ignition on a phase boundary is then located to 1 µs, however long the plan)."""
    if t1 <= t0:
        return ()
    t = np.linspace(t0, t1, samples)
    knots = np.asarray(knots, dtype=float)
    if knots.size:
        t = np.unique(np.clip(np.concatenate([t, knots - 1e-6, knots + 1e-6]), t0, t1))
    low = np.asarray(thrust(t)) < threshold
    coasts, i = [], 0
    while i < t.size:
        if not low[i]:
            i += 1
            continue
        j = i
        while j + 1 < t.size and low[j + 1]:
            j += 1
        start, end = t[i], t[j]
        if knots.size:
            # a switch between two samples that bracket a knot is on the knot (a phase boundary): exact engine
            # on/off times, on which the simulator and the engine's predictions end their steps
            if i > 0:
                inside = knots[(knots > t[i - 1]) & (knots <= t[i])]
                start = float(inside[-1]) if inside.size else start
            if j + 1 < t.size:
                inside = knots[(knots >= t[j]) & (knots < t[j + 1])]
                end = float(inside[0]) if inside.size else end
        if end - start > 2.0 * (t1 - t0) / samples:     # ignore isolated dips of one sample
            coasts.append(Coast(float(start), float(end), attitude(start), attitude(end)))
        i = j + 1
    return tuple(coasts)


@dataclass(frozen=True, eq=False)
class ActivePlan:
    """One plan as flown (see the module docstring)."""

    snapshot: PlanSnapshot
    solution: object                   # the core Solution (warm start of the next solve)
    t_start: float
    t_end: float
    max_thrust: float
    thrust: Callable[[float], float]
    attitude: Callable[[float], np.ndarray]
    direction: Callable[[np.ndarray], np.ndarray]
    coasts: tuple[Coast, ...] = ()
    cutoff_time: float | None = None
    status: CommandStatus = CommandStatus.OK
    reason: str = ""
    throttle: tuple[float, float] | None = None
    burn_hold: tuple[float, float, float, np.ndarray] | None = None   # (from, to, thrust, attitude) held
    unmoved: "ActivePlan | None" = None          # this plan before its engine-off move (moves never compound)

    @classmethod
    def build(cls, snapshot: PlanSnapshot, solution, node_times, node_thrust, node_quaternions, *, max_thrust: float,
              direction, thrust_mode: str = "lgl", attitude_mode: str = "quaternion",
              thrust_interpolant=None, coast_threshold: float = 1e-3, status=CommandStatus.OK,
              reason: str = "", cutoff_time: float | None = None) -> "ActivePlan":
        t = np.asarray(node_times, dtype=float)
        if thrust_mode == "lgl" and thrust_interpolant is not None:
            raw = thrust_interpolant
        else:
            keep = np.ones(t.size, dtype=bool)
            keep[:-1] = np.diff(t) > 1e-9
            raw = CubicSpline(t[keep], np.asarray(node_thrust)[keep])
        t0, t1 = float(t[0]), float(t[-1])

        def thrust_many(x):
            return np.clip(raw(np.clip(np.asarray(x, dtype=float), t0, t1)), 0.0, max_thrust)

        one = getattr(raw, "_at", None)      # the LGL interpolant's scalar path (the predictions' ~10^4 calls)

        def thrust(x: float) -> float:
            if one is not None and isinstance(x, (float, int)):
                return min(max(one(min(max(float(x), t0), t1)), 0.0), max_thrust)
            return float(np.atleast_1d(thrust_many(x))[0])

        attitude = (QuaternionSpline if attitude_mode == "quaternion" else EulerSpline)(t, node_quaternions)
        knots = getattr(raw, "knots", ())
        coasts = (find_coasts(thrust_many, attitude, t0, t1, coast_threshold * max_thrust, knots=knots)
                  if coast_threshold > 0 else ())
        return cls(snapshot, solution, t0, t1, max_thrust, thrust, attitude, direction, coasts, cutoff_time,
                   CommandStatus(status), reason)

    def with_status(self, status: CommandStatus, reason: str = "") -> "ActivePlan":
        return replace(self, status=CommandStatus(status), reason=reason)

    def with_cutoff(self, cutoff_time: float | None) -> "ActivePlan":
        return replace(self, cutoff_time=cutoff_time)

    def with_throttle(self, scale: float | None, t_from: float = 0.0) -> "ActivePlan":
        """The same plan with its thrust scaled by ``scale`` from ``t_from`` on (None: unthrottled)."""
        return replace(self, throttle=None if scale is None else (float(scale), float(t_from)))

    def with_engine_off(self, planned: float, actual: float, *, hold_from_s: float = 1e-3) -> "ActivePlan":
        """The same plan with the coast that starts at ``planned`` (to 1 ms) starting at ``actual`` instead
        (module docstring); ``actual`` past the planned start holds the command ``hold_from_s`` before it.
        A plan already moved is moved again from its original coasts. Raises ValueError if the plan has no coast starting at ``planned``."""
        original = self.unmoved if self.unmoved is not None else self
        if original is not self:
            return original.with_engine_off(planned, actual, hold_from_s=hold_from_s)
        base = replace(self, burn_hold=None, unmoved=self)
        matches = [k for k, c in enumerate(self.coasts) if abs(c.start - planned) <= 1e-3]
        if not matches:
            raise ValueError(f"no coast of plan {self.snapshot.plan_id} starts at {planned:.3f} s")
        k = matches[0]
        coast = self.coasts[k]
        actual = min(float(actual), coast.end)
        if actual <= coast.start:
            moved = Coast(actual, coast.end, self.attitude(actual), coast.attitude_end)
            return replace(base, coasts=self.coasts[:k] + (moved,) + self.coasts[k + 1:])
        t_held = coast.start - hold_from_s
        q = self.attitude(t_held)
        moved = Coast(actual, coast.end, q, coast.attitude_end)
        return replace(base, coasts=self.coasts[:k] + (moved,) + self.coasts[k + 1:],
                       burn_hold=(coast.start, actual, self.thrust(t_held), q))

    def planned_thrust(self, t: float) -> float:
        """The plan's own thrust at ``t`` (no coast, cutoff or throttle applied)."""
        return self.thrust(t)

    def coast_at(self, t: float) -> Coast | None:
        for coast in self.coasts:
            if coast.start <= t <= coast.end:
                return coast
        return None

    def _evaluate(self, t: float) -> tuple[str, float, np.ndarray]:
        """("cutoff" | "coast" | "burn", thrust, attitude) at ``t``: the one place the plan's commands are
        decided (cut-off, then a coast's hold or slew, then a held burn, the plan's own, the throttle)."""
        if self.cutoff_time is not None and t >= self.cutoff_time:
            return "cutoff", 0.0, self.attitude(self.cutoff_time)
        coast = self.coast_at(t)
        if coast is not None:
            if coast.end >= self.t_end - 1e-9:
                return "coast", 0.0, coast.attitude_start                 # the plan ends coasting: hold
            return "coast", 0.0, smooth_slew(coast.attitude_start, coast.attitude_end, t, coast.start, coast.end)
        if self.burn_hold is not None and self.burn_hold[0] <= t < self.burn_hold[1]:
            q, thrust = self.burn_hold[3], self.burn_hold[2]     # the burn extended past its planned end
        else:
            q, thrust = self.attitude(t), self.thrust(t)
        if self.throttle is not None and t >= self.throttle[1]:
            thrust *= self.throttle[0]
        return "burn", thrust, q

    def thrust_and_attitude(self, t: float) -> tuple[float, np.ndarray]:
        """(thrust, attitude) of :meth:`command` at ``t``, without building the command: what the engine's
        predictions integrate (their RK4 stages evaluate the flown commands some 10^4 times a flight)."""
        _, thrust, q = self._evaluate(t)
        return thrust, q

    def command(self, t: float) -> Command:
        snap = self.snapshot
        base = dict(time=float(t), plan_id=snap.plan_id, plan_age=float(t - self.t_start),
                    state_sequence=snap.state_sequence)
        kind, thrust, q = self._evaluate(t)
        if kind == "cutoff":
            return Command(status=CommandStatus.CUTOFF, thrust=0.0, thrust_direction=self.direction(q), attitude=q,
                           reason=f"cutoff at t = {self.cutoff_time:.3f} s", controls={"T": 0.0}, **base)
        if kind == "coast":
            return Command(status=CommandStatus.COAST, thrust=0.0, thrust_direction=self.direction(q), attitude=q,
                           reason="zero-thrust arc: slewing to the next ignition attitude", controls={"T": 0.0},
                           **base)
        reason = self.reason
        if t > self.t_end:
            reason = (reason + "; " if reason else "") + "past the end of the plan: holding its last command"
        return Command(status=self.status, thrust=thrust, thrust_direction=self.direction(q), attitude=q,
                       reason=reason, controls={"T": thrust, "qx": float(q[0]), "qy": float(q[1]),
                                                "qz": float(q[2]), "qw": float(q[3])}, **base)


__all__ = ["ActivePlan", "Coast", "PiecewiseLglInterpolant", "find_coasts"]
