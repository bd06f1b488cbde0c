"""LGL nodes, quadrature weights, differentiation matrix and barycentric Lagrange interpolation.

Convention (Rea 2001, Ch. 2.2): ``n_points`` = N counts all LGL points including both ends,
so the nodes are t_1 = -1, t_N = +1 and the N - 2 roots of L'_{N-1}, where L_{N-1} is the Legendre
polynomial of degree N - 1. The Lagrange interpolant through the N points has degree N - 1.

* D (eq. 2.35):  D_ij = L_{N-1}(t_i) / (L_{N-1}(t_j) (t_i - t_j)) for i != j. The diagonal is set to
  minus the off-diagonal row sum (so D·1 = 0 to round-off); it equals -N(N-1)/4, 0, ..., 0, +N(N-1)/4
  in exact arithmetic but the negative-sum form is 20-200x more accurate at large N.
  D differentiates polynomials of degree <= N - 1 exactly.
* Weights (Fahroo–Ross, not in the thesis): w_j = 2 / (N (N-1) L_{N-1}(t_j)^2); the quadrature
  sum_j w_j p(t_j) is exact for polynomials of degree <= 2N - 3.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np


def legendre(degree: int, x: np.ndarray) -> np.ndarray:
    """Legendre polynomial L_degree(x) by the three-term recurrence
    (k+1) L_{k+1} = (2k+1) x L_k - k L_{k-1}."""
    x = np.asarray(x, dtype=float)
    previous, current = np.ones_like(x), x.copy()
    if degree == 0:
        return previous
    for k in range(1, degree):
        previous, current = current, ((2 * k + 1) * x * current - k * previous) / (k + 1)
    return current


@lru_cache(maxsize=None)
def _lgl_nodes_cached(n_points: int) -> tuple[float, ...]:
    if n_points < 2:
        raise ValueError(f"an LGL grid needs at least 2 points, got {n_points}")
    degree = n_points - 1
    # Newton iteration on (1 - x^2) L'_degree(x) = 0, written through the recurrence as in
    # Greg von Winckel's lglnodes; started from the Chebyshev–Gauss–Lobatto points, which
    # interlace the LGL points and give quadratic convergence in a handful of steps.
    x = -np.cos(np.pi * np.arange(n_points) / degree)
    x_old = np.full_like(x, 2.0)
    for _ in range(100):
        if np.max(np.abs(x - x_old)) <= 1e-15:
            break
        x_old = x.copy()
        p_prev = np.ones_like(x)
        p_curr = x.copy()
        for k in range(2, n_points):
            p_prev, p_curr = p_curr, ((2 * k - 1) * x * p_curr - (k - 1) * p_prev) / k
        # p_curr = L_degree(x), p_prev = L_{degree-1}(x)
        x = x_old - (x * p_curr - p_prev) / (n_points * p_curr)
    x[0], x[-1] = -1.0, 1.0
    return tuple(np.sort(x))


def lgl_nodes(n_points: int) -> np.ndarray:
    """The N = ``n_points`` LGL nodes on [-1, 1], ascending: -1, roots of L'_{N-1}, +1."""
    return np.array(_lgl_nodes_cached(int(n_points)))


def lgl_weights(n_points: int) -> np.ndarray:
    """Gauss–Lobatto weights w_j = 2 / (N (N-1) L_{N-1}(t_j)^2); sum(w) = 2."""
    n = int(n_points)
    nodes = lgl_nodes(n)
    return 2.0 / (n * (n - 1) * legendre(n - 1, nodes) ** 2)


def differentiation_matrix(n_points: int) -> np.ndarray:
    """Rea's eq. 2.35: D_ij = L_{N-1}(t_i) / (L_{N-1}(t_j) (t_i - t_j)), i != j; diagonal by the
    negative-sum trick so that each row sums to zero. ẏ(t_i) ≈ sum_j D_ij y_j on [-1, 1]."""
    n = int(n_points)
    nodes = lgl_nodes(n)
    legendre_at_nodes = legendre(n - 1, nodes)
    difference = nodes[:, None] - nodes[None, :]
    np.fill_diagonal(difference, 1.0)
    matrix = (legendre_at_nodes[:, None] / legendre_at_nodes[None, :]) / difference
    np.fill_diagonal(matrix, 0.0)
    np.fill_diagonal(matrix, -matrix.sum(axis=1))
    return matrix


def barycentric_weights(nodes: np.ndarray) -> np.ndarray:
    """Barycentric weights b_j = 1 / prod_{m != j} (x_j - x_m), normalised to max |b| = 1
    (the normalisation cancels in the second barycentric formula and avoids overflow)."""
    nodes = np.asarray(nodes, dtype=float)
    difference = nodes[:, None] - nodes[None, :]
    np.fill_diagonal(difference, 1.0)
    # Sum of logs instead of a product: no overflow/underflow for N up to several hundred.
    log_magnitude = -np.sum(np.log(np.abs(difference)), axis=1)
    sign = np.prod(np.sign(difference), axis=1)
    weights = sign * np.exp(log_magnitude - log_magnitude.max())
    return weights


def barycentric_matrix(nodes: np.ndarray, points: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Matrix E with E @ y = p(points), where p is the Lagrange interpolant of (nodes, y).

    Second (true) barycentric formula: p(x) = sum_j (b_j y_j / (x - x_j)) / sum_j (b_j / (x - x_j));
    rows for points that coincide with a node are the unit vector of that node.
    """
    nodes = np.asarray(nodes, dtype=float)
    points = np.atleast_1d(np.asarray(points, dtype=float))
    if weights is None:
        weights = barycentric_weights(nodes)
    difference = points[:, None] - nodes[None, :]
    exact_row, exact_col = np.nonzero(difference == 0.0)
    difference[exact_row, :] = 1.0  # placeholder, rows overwritten below
    terms = weights[None, :] / difference
    with np.errstate(divide="ignore", invalid="ignore"):  # placeholder rows sum to ~0; discarded
        matrix = terms / terms.sum(axis=1, keepdims=True)
    matrix[exact_row, :] = 0.0
    matrix[exact_row, exact_col] = 1.0
    return matrix


def barycentric_interpolate(nodes: np.ndarray, values: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Evaluate the Lagrange interpolant of ``values`` (shape (N,) or (N, m)) at ``points``."""
    return barycentric_matrix(nodes, points) @ np.asarray(values, dtype=float)


@dataclass(frozen=True, eq=False)
class LGLBasis:
    """Everything a segment of N = ``n_points`` LGL points needs, computed once.

    Attributes
    ----------
    n_points : N, number of points (polynomial degree N - 1).
    nodes : t_j on [-1, 1].
    weights : Gauss–Lobatto weights w_j.
    differentiation : D (N x N), eq. 2.35.
    barycentric : barycentric weights of the nodes.
    """

    n_points: int
    nodes: np.ndarray
    weights: np.ndarray
    differentiation: np.ndarray
    barycentric: np.ndarray

    def interpolation_matrix(self, points: np.ndarray) -> np.ndarray:
        """Barycentric interpolation matrix from node values to values at ``points`` in [-1, 1]."""
        return barycentric_matrix(self.nodes, points, self.barycentric)


@lru_cache(maxsize=None)
def lgl_basis(n_points: int) -> LGLBasis:
    """Cached :class:`LGLBasis` for N = ``n_points`` points."""
    nodes = lgl_nodes(n_points)
    basis = LGLBasis(
        n_points=int(n_points),
        nodes=nodes,
        weights=lgl_weights(n_points),
        differentiation=differentiation_matrix(n_points),
        barycentric=barycentric_weights(nodes),
    )
    for array in (basis.nodes, basis.weights, basis.differentiation, basis.barycentric):
        array.setflags(write=False)  # shared through the cache: must not be mutated
    return basis
