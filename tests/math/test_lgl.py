"""LGL mathematics against closed forms and Rea (2001) Ch. 2 (N = number of points, thesis convention)."""
import numpy as np
import pytest

from ps_guidance.lgl import (barycentric_interpolate, barycentric_matrix, differentiation_matrix, legendre,
                             lgl_nodes, lgl_weights)

# Rea (2001), Fig. 2-2: six LGL points. Tolerance 1e-6: the thesis prints 6 decimals.
NODES_6 = np.array([-1.0, -0.765055, -0.285232, 0.285232, 0.765055, 1.0])

# Rea (2001), eq. 2.14, printed with 2 decimals (its rounding is inconsistent by one unit in the
# last place, e.g. -1.78 vs 1.79 for ±1.7864; tolerance 0.01 covers the print).
D6_THESIS = np.array([
    [-7.50, 10.14, -4.04, 2.24, -1.35, 0.50],
    [-1.78, 0.00, 2.52, -1.15, 0.65, -0.24],
    [0.49, -1.72, 0.00, 1.75, -0.79, 0.27],
    [-0.27, 0.79, -1.75, 0.00, 1.72, -0.49],
    [0.23, -0.65, 1.15, -2.52, 0.00, 1.79],
    [-0.50, 1.35, -2.24, 4.04, -10.14, 7.50],
])


def test_six_nodes_match_rea_fig_2_2():
    np.testing.assert_allclose(lgl_nodes(6), NODES_6, atol=1e-6)


def test_interior_nodes_are_roots_of_legendre_derivative():
    for n in (6, 17, 40):
        interior = lgl_nodes(n)[1:-1]
        derivative = np.polynomial.legendre.Legendre.basis(n - 1).deriv()
        np.testing.assert_allclose(derivative(interior), 0.0, atol=1e-10 * n ** 2)


def test_d6_matches_rea_eq_2_14():
    np.testing.assert_allclose(differentiation_matrix(6), D6_THESIS, atol=0.0101)
    # Corners: -N(N-1)/4 and +N(N-1)/4 = ∓7.5 (eq. 2.35).
    assert differentiation_matrix(6)[0, 0] == pytest.approx(-7.5, abs=1e-12)
    assert differentiation_matrix(6)[-1, -1] == pytest.approx(7.5, abs=1e-12)


@pytest.mark.parametrize("n", [6, 12, 20, 30])
def test_d_is_exact_up_to_degree_n_minus_1_and_not_beyond(n):
    x = lgl_nodes(n)
    D = differentiation_matrix(n)
    for degree in range(n):
        p = np.polynomial.legendre.Legendre.basis(degree)
        np.testing.assert_allclose(D @ p(x), p.deriv()(x), atol=1e-10 * max(1, degree ** 2))
    # Sharpness: degree N is not differentiated exactly.
    p = np.polynomial.legendre.Legendre.basis(n)
    assert np.max(np.abs(D @ p(x) - p.deriv()(x))) > 1e-3


@pytest.mark.parametrize("n", [3, 6, 15, 30])
def test_weights_integrate_degree_2n_minus_3_exactly_and_not_2n_minus_2(n):
    x, w = lgl_nodes(n), lgl_weights(n)
    for degree in range(2 * n - 2):
        exact = 2.0 / (degree + 1) if degree % 2 == 0 else 0.0
        assert w @ x ** degree == pytest.approx(exact, abs=1e-13)
    # Sharpness: ∫ P_{N-1}² = 2/(2N-1) is not reproduced (the LGL weights give 2/(N-1)).
    assert abs(w @ legendre(n - 1, x) ** 2 - 2.0 / (2 * n - 1)) > 1e-3


def test_six_point_weights():
    # w_j = 2/(N(N-1) L_{N-1}(t_j)^2): 1/15 at the ends, sum 2.
    w = lgl_weights(6)
    assert w[0] == pytest.approx(1.0 / 15.0, abs=1e-14)
    assert w.sum() == pytest.approx(2.0, abs=1e-14)
    np.testing.assert_allclose(w, [0.0667, 0.3785, 0.5549, 0.5549, 0.3785, 0.0667], atol=5e-5)


def test_rows_sum_to_zero_and_antisymmetry():
    D = differentiation_matrix(11)
    np.testing.assert_allclose(D.sum(axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose(D, -D[::-1, ::-1], atol=1e-12)  # D_ij = -D_{N+1-i, N+1-j}


def test_barycentric_interpolation_reproduces_polynomials_of_degree_n_minus_1():
    n = 15
    x = lgl_nodes(n)
    points = np.linspace(-1, 1, 101)
    p = np.polynomial.Polynomial(np.random.default_rng(3).standard_normal(n))
    np.testing.assert_allclose(barycentric_interpolate(x, p(x), points), p(points), atol=1e-11)
    # At the nodes the interpolation matrix is the identity (exact hits handled specially).
    np.testing.assert_allclose(barycentric_matrix(x, x), np.eye(n), atol=0.0)


def test_barycentric_interpolation_converges_for_smooth_function():
    points = np.linspace(-1, 1, 57)
    errors = [np.max(np.abs(barycentric_interpolate(lgl_nodes(n), np.exp(np.sin(3 * lgl_nodes(n))), points)
                            - np.exp(np.sin(3 * points)))) for n in (8, 16, 32)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-8
