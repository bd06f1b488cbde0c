"""Legendre–Gauss–Lobatto (LGL) mathematics: nodes, weights, differentiation matrix, interpolation.

Pure numpy. **N convention (Rea 2001, thesis): N is the number of LGL points on [-1, 1], both ends
included; the interpolating polynomial has degree N - 1.** Every function here takes ``n_points``.
"""
from ps_guidance.lgl.nodes import (
    LGLBasis,
    barycentric_interpolate,
    barycentric_matrix,
    barycentric_weights,
    differentiation_matrix,
    legendre,
    lgl_basis,
    lgl_nodes,
    lgl_weights,
)

__all__ = [
    "LGLBasis",
    "barycentric_interpolate",
    "barycentric_matrix",
    "barycentric_weights",
    "differentiation_matrix",
    "legendre",
    "lgl_basis",
    "lgl_nodes",
    "lgl_weights",
]
