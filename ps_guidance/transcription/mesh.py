"""Meshes: how each phase is cut into LGL segments ("soft knots", Rea Ch. 8.5.2 idea 5).

N convention: ``points[k]`` is N_k, the **number of LGL points** of segment k (thesis convention;
polynomial degree N_k - 1). Segment k covers the fraction [breaks[k], breaks[k+1]] of the phase
duration. States are continuous at the knots by construction: the last node of segment k and the
first node of segment k + 1 are the same state variable, so a phase has
``sum(points) - (segments - 1)`` distinct state nodes.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ps_guidance.lgl import lgl_basis


@dataclass(frozen=True)
class PhaseMesh:
    """LGL segments of one phase: ``points`` (N_k per segment) and ``breaks`` (fractions 0 … 1)."""

    points: tuple[int, ...]
    breaks: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.breaks) != len(self.points) + 1:
            raise ValueError("a mesh with K segments needs K + 1 breaks")
        if any(n < 2 for n in self.points):
            raise ValueError("each segment needs at least 2 LGL points")
        breaks = np.asarray(self.breaks)
        if breaks[0] != 0.0 or breaks[-1] != 1.0 or np.any(np.diff(breaks) <= 0.0):
            raise ValueError(f"breaks must increase strictly from 0 to 1, got {self.breaks}")

    @classmethod
    def uniform(cls, points: int, segments: int = 1) -> "PhaseMesh":
        """``segments`` equal segments of N = ``points`` LGL points each."""
        return cls(tuple([int(points)] * segments), tuple(np.linspace(0.0, 1.0, segments + 1).tolist()))

    @classmethod
    def from_fractions(cls, points: int | tuple[int, ...], fractions: tuple[float, ...]) -> "PhaseMesh":
        """Segments of relative lengths ``fractions`` (normalised to sum 1); ``points`` per segment."""
        fractions = np.asarray(fractions, dtype=float)
        breaks = np.concatenate([[0.0], np.cumsum(fractions / fractions.sum())])
        breaks[-1] = 1.0
        if isinstance(points, int):
            points = (points,) * len(fractions)
        return cls(tuple(int(n) for n in points), tuple(breaks.tolist()))

    @property
    def n_segments(self) -> int:
        return len(self.points)

    @cached_property
    def segment_state_offsets(self) -> tuple[int, ...]:
        """Index of each segment's first node in the phase's distinct state nodes."""
        return tuple(int(v) for v in np.concatenate([[0], np.cumsum(np.asarray(self.points[:-1]) - 1)]))

    @property
    def n_state_nodes(self) -> int:
        return int(sum(self.points) - (self.n_segments - 1))

    @property
    def n_collocation_nodes(self) -> int:
        """Σ N_k: nodes counted per segment (knots twice)."""
        return int(sum(self.points))

    @cached_property
    def state_node_fractions(self) -> np.ndarray:
        """Position of each distinct state node as a fraction of the phase duration."""
        fractions = np.empty(self.n_state_nodes)
        for k, offset in enumerate(self.segment_state_offsets):
            fractions[offset:offset + self.points[k]] = self.segment_fractions(k)
        return fractions

    @cached_property
    def collocation_fractions(self) -> np.ndarray:
        """Fractions of the (segment, node) grid, segment-major; knots appear twice."""
        return np.concatenate([self.segment_fractions(k) for k in range(self.n_segments)])

    def segment_fractions(self, k: int) -> np.ndarray:
        """f_k + (τ + 1)/2 · (f_{k+1} - f_k) for the LGL nodes τ of segment k (Rea eq. 2.20)."""
        nodes = lgl_basis(self.points[k]).nodes
        return self.breaks[k] + 0.5 * (nodes + 1.0) * (self.breaks[k + 1] - self.breaks[k])

    def collocation_slices(self) -> tuple[slice, ...]:
        """Slices of each segment in the (segment, node) grid."""
        starts = np.concatenate([[0], np.cumsum(self.points)])
        return tuple(slice(int(starts[k]), int(starts[k + 1])) for k in range(self.n_segments))

    def state_node_of_collocation(self) -> np.ndarray:
        """For each (segment, node) entry, the index of its distinct state node."""
        return np.concatenate([offset + np.arange(n) for offset, n in zip(self.segment_state_offsets, self.points)])


@dataclass(frozen=True)
class Mesh:
    """A :class:`PhaseMesh` per phase, by phase name."""

    phases: tuple[tuple[str, PhaseMesh], ...]

    @classmethod
    def uniform(cls, problem, points: int = 20, segments: int = 1) -> "Mesh":
        """Every phase gets ``segments`` equal segments of N = ``points`` LGL points."""
        return cls(tuple((p.name, PhaseMesh.uniform(points, segments)) for p in problem.phases))

    @classmethod
    def of(cls, **phase_meshes: PhaseMesh) -> "Mesh":
        return cls(tuple(phase_meshes.items()))

    def __getitem__(self, phase_name: str) -> PhaseMesh:
        for name, mesh in self.phases:
            if name == phase_name:
                return mesh
        raise KeyError(f"mesh has no phase {phase_name!r}")

    def replace(self, phase_name: str, mesh: PhaseMesh) -> "Mesh":
        return Mesh(tuple((n, mesh if n == phase_name else m) for n, m in self.phases))

    def describe(self) -> str:
        return "; ".join(f"{n}: {'+'.join(str(p) for p in m.points)} pts" for n, m in self.phases)
