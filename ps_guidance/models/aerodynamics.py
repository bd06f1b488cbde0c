"""Body-axis aerodynamic coefficient models (Rea 2001 §6.6.10-6.6.12, eqs. 6.78-6.79, 6.104, 6.107).

Every model has ``reference_area`` [m^2] and ``body_coefficients(vbx, vby, vbz, mach, ops=None)`` returning
(C_Bx, C_By, C_Bz) for the body-frame air-relative velocity V_B [m/s] and Mach number. The aerodynamic force
is A_B = q A_ref C_B in body axes and A_I = R(q) A_B inertial (eqs. 6.78-6.79, 6.90).

* :class:`SimplifiedAerodynamics` — Table 7.3, eq. 6.107: C_Bx const, C_By = dC_By/dbeta * beta,
  C_Bz = dC_Bz/dalpha * alpha. Generic (floats / numpy / CasADi). Smooth wherever V_Bx > 0.
* :class:`TabularAerodynamics` — C_A(M, alpha_tot), C_N(M, alpha_tot) table, body coefficients by eq. 6.104:
  C_Bx = -C_A, C_By = -C_N sin phi, C_Bz = -C_N cos phi. Bilinear interpolation (the thesis used linear);
  numpy/float only — the truth simulator's model.
* :class:`SmoothTabularAerodynamics` — the same table as a C^2 CasADi model for the NLP. alpha_tot and phi
  are not differentiable at zero crossflow (the launch state itself has zero crossflow), so the table is
  re-expressed in smooth variables: c = cos alpha_tot = V_Bx/|V_B| and g_N = C_N / sin alpha_tot (finite
  at 0 and 180 deg because C_N is odd in alpha). Then C_N sin phi = g_N V_By/|V_B| and
  C_N cos phi = g_N V_Bz/|V_B|, smooth in V_B. C_A and g_N are cubic B-splines over (M, c).
* :class:`AxialCorrectedAerodynamics` — any of the above with its axial coefficient corrected by a smooth
  function of Mach, δC_A(M) = Σ c_k φ_k(M) (:class:`MachBasis`); the in-flight estimate of the guidance's
  axial-force error (:mod:`ps_guidance.realtime.estimation`). Generic (floats / numpy / CasADi).
"""
from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ._ops import ops_for
from .data import generic_launcher_aero


@dataclass(frozen=True)
class SimplifiedAerodynamics:
    """Rea (2001) Table 7.3 simplified linear aerodynamics (eq. 6.107), used in the guidance optimizer.

    Attributes
    ----------
    axial_coefficient:
        C_Bx, constant body-X force coefficient (-0.6: a drag-like force towards -X).
    sideforce_slope:
        dC_By/dbeta [1/rad] (-4.0). The thesis does not state the unit; per radian is the natural reading.
    normal_force_slope:
        dC_Bz/dalpha [1/rad] (-4.0; printed "dC_Bz/da" in Table 7.3).
    reference_area:
        A_ref [m^2] (61).
    """

    axial_coefficient: float = -0.6
    sideforce_slope: float = -4.0
    normal_force_slope: float = -4.0
    reference_area: float = 61.0
    uses_mach = False

    def body_coefficients(self, vbx, vby, vbz, mach=None, ops=None):
        """(C_Bx, C_By, C_Bz) with alpha = atan2(V_Bz, V_Bx), beta = asin(V_By / |V_B|) (eqs. 6.93-6.97)."""
        ops = ops or ops_for(vbx, vby, vbz)
        v = ops.sqrt(vbx * vbx + vby * vby + vbz * vbz)
        alpha = ops.atan2(vbz, vbx)
        beta = ops.asin(vby / v)
        return (self.axial_coefficient + 0.0 * v, self.sideforce_slope * beta, self.normal_force_slope * alpha)


@dataclass(frozen=True, eq=False)
class AeroTable:
    """A C_A(M, alpha_tot), C_N(M, alpha_tot) table of an axisymmetric vehicle.

    Attributes
    ----------
    mach:
        Increasing Mach numbers (n_M,).
    alpha_total_deg:
        Increasing total angles of attack [deg] (n_a,), from 0 to 180.
    axial:
        C_A, shape (n_M, n_a); positive = force towards body -X.
    normal:
        C_N, shape (n_M, n_a); positive = force opposing the crossflow.
    reference_area:
        A_ref [m^2] of the coefficients.
    """

    mach: np.ndarray
    alpha_total_deg: np.ndarray
    axial: np.ndarray
    normal: np.ndarray
    reference_area: float

    @classmethod
    def generic_launcher(cls) -> "AeroTable":
        """The shipped generic launcher table ([ours], see :mod:`ps_guidance.models.aero_table`)."""
        d = generic_launcher_aero
        return cls(np.array(d.MACH, dtype=float), np.array(d.ALPHA_TOTAL_DEG, dtype=float),
                   np.array(d.AXIAL_FORCE_COEFFICIENT, dtype=float),
                   np.array(d.NORMAL_FORCE_COEFFICIENT, dtype=float), float(d.REFERENCE_AREA_M2))


def _cell(grid: list, value: float):
    """Index i and fraction s with grid[i] <= value <= grid[i+1] (value clamped to the grid)."""
    if value <= grid[0]:
        return 0, 0.0
    if value >= grid[-1]:
        return len(grid) - 2, 1.0
    i = bisect.bisect_right(grid, value) - 1
    return i, (value - grid[i]) / (grid[i + 1] - grid[i])


class TabularAerodynamics:
    """Bilinear C_A, C_N table model (numpy/float; the truth simulator's tabular aerodynamics).

    Mach and alpha_tot are clamped to the table's range (constant extrapolation).
    """

    uses_mach = True

    def __init__(self, table: AeroTable | None = None):
        self.table = table or AeroTable.generic_launcher()
        self.reference_area = self.table.reference_area
        self._mach = self.table.mach.tolist()
        self._alpha = np.radians(self.table.alpha_total_deg).tolist()
        self._ca = self.table.axial.tolist()
        self._cn = self.table.normal.tolist()

    def axial_normal(self, mach: float, alpha_total: float):
        """(C_A, C_N) at Mach ``mach`` and total angle of attack ``alpha_total`` [rad] (floats)."""
        i, s = _cell(self._mach, mach)
        j, t = _cell(self._alpha, alpha_total)
        ca, cn = self._ca, self._cn
        w00, w01, w10, w11 = (1 - s) * (1 - t), (1 - s) * t, s * (1 - t), s * t
        c_a = w00 * ca[i][j] + w01 * ca[i][j + 1] + w10 * ca[i + 1][j] + w11 * ca[i + 1][j + 1]
        c_n = w00 * cn[i][j] + w01 * cn[i][j + 1] + w10 * cn[i + 1][j] + w11 * cn[i + 1][j + 1]
        return c_a, c_n

    def body_coefficients(self, vbx, vby, vbz, mach, ops=None):
        """(C_Bx, C_By, C_Bz) by eq. 6.104 (floats or numpy arrays)."""
        if np.ndim(vbx) or np.ndim(vby) or np.ndim(vbz) or np.ndim(mach):
            vbx, vby, vbz, mach = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (vbx, vby, vbz, mach)))
            out = np.array([self.body_coefficients(*args) for args in
                            zip(vbx.ravel().tolist(), vby.ravel().tolist(), vbz.ravel().tolist(), mach.ravel().tolist())])
            return tuple(out[:, k].reshape(vbx.shape) for k in range(3))
        crossflow = math.sqrt(vby * vby + vbz * vbz)
        c_a, c_n = self.axial_normal(mach, math.atan2(crossflow, vbx))
        if crossflow == 0.0:
            return -c_a, 0.0, 0.0
        return -c_a, -c_n * vby / crossflow, -c_n * vbz / crossflow


class SmoothTabularAerodynamics:
    """C^2 CasADi version of an :class:`AeroTable` for the NLP (see the module docstring for the variables).

    The (M, alpha_tot) table is resampled exactly at its own nodes onto the grid (M, c = cos alpha_tot);
    g_N = C_N / sin alpha_tot at alpha_tot = 0 and 180 deg is the even (quadratic in alpha) extrapolation of
    the two neighbouring nodes. Mach is clamped to the table range. Accepts CasADi symbols or numbers.
    """

    uses_mach = True

    def __init__(self, table: AeroTable | None = None):
        import casadi as ca

        self.table = table or AeroTable.generic_launcher()
        self.reference_area = self.table.reference_area
        alpha = np.radians(self.table.alpha_total_deg)
        if not (np.isclose(alpha[0], 0.0) and np.isclose(alpha[-1], np.pi)):
            raise ValueError("the smooth table model needs alpha_total from 0 to 180 deg")
        sin_a = np.sin(alpha)
        g_n = np.empty_like(self.table.normal)
        g_n[:, 1:-1] = self.table.normal[:, 1:-1] / sin_a[1:-1]
        g_n[:, 0] = self._even_extrapolation(alpha[1], alpha[2], g_n[:, 1], g_n[:, 2])
        d1, d2 = np.pi - alpha[-2], np.pi - alpha[-3]
        g_n[:, -1] = self._even_extrapolation(d1, d2, g_n[:, -2], g_n[:, -3])
        order = np.argsort(np.cos(alpha))  # c must increase: 180 deg first
        c_grid = np.cos(alpha)[order]
        c_grid[0], c_grid[-1] = -1.0, 1.0
        self._c_grid = c_grid
        mach = self.table.mach
        self._mach_range = (float(mach[0]), float(mach[-1]))
        self._axial = ca.interpolant("C_A", "bspline", [mach, c_grid], self.table.axial[:, order].ravel(order="F"))
        self._g_normal = ca.interpolant("g_N", "bspline", [mach, c_grid], g_n[:, order].ravel(order="F"))

    @staticmethod
    def _even_extrapolation(x1, x2, y1, y2):
        """Value at 0 of y = y0 + y2 x^2 through (x1, y1), (x2, y2)."""
        return (y1 * x2 * x2 - y2 * x1 * x1) / (x2 * x2 - x1 * x1)

    def _coefficients_casadi(self, vbx, vby, vbz, mach):
        import casadi as ca

        v = ca.sqrt(vbx * vbx + vby * vby + vbz * vbz)
        c = ca.fmin(ca.fmax(vbx / v, -1.0), 1.0)
        m = ca.fmin(ca.fmax(mach, self._mach_range[0]), self._mach_range[1])
        arg = ca.vertcat(m, c)
        c_a = self._axial(arg)
        g_n = self._g_normal(arg)
        return -c_a, -g_n * vby / v, -g_n * vbz / v

    def axial_normal(self, mach, alpha_total):
        """(C_A, C_N) of the smooth model at numeric Mach and alpha_tot [rad] (for accuracy checks)."""
        import casadi as ca

        m = np.clip(np.asarray(mach, dtype=float), *self._mach_range).reshape(1, -1)
        a = np.asarray(alpha_total, dtype=float).reshape(1, -1)
        arg = ca.DM(np.vstack([np.broadcast_to(m, a.shape) if m.size == 1 else m, np.cos(a)]))
        c_a = np.array(self._axial(arg)).ravel()
        c_n = np.array(self._g_normal(arg)).ravel() * np.sin(a).ravel()
        return c_a, c_n

    def body_coefficients(self, vbx, vby, vbz, mach, ops=None):
        """(C_Bx, C_By, C_Bz); CasADi expressions for symbolic input (1 x N rows map elementwise), numpy
        arrays / floats otherwise."""
        if any(type(x).__module__.startswith("casadi") for x in (vbx, vby, vbz, mach)):
            return self._coefficients_casadi(vbx, vby, vbz, mach)
        import casadi as ca

        shape = np.broadcast(vbx, vby, vbz, mach).shape
        args = [ca.DM(np.broadcast_to(np.asarray(x, dtype=float), shape).reshape(1, -1)) for x in (vbx, vby, vbz, mach)]
        out = [np.array(ca.DM(v)).reshape(shape) for v in self._coefficients_casadi(*args)]
        return tuple(float(o) if o.ndim == 0 else o for o in out)


@dataclass(frozen=True)
class MachBasis:
    """Normalised Gaussian radial basis functions of the nominal Mach number M = V_air / ``speed_of_sound``:
    φ_k(M) = g_k / Σ_j g_j with g_k = exp(−½ ((ξ(M) − ξ_k) / w)²), on knots equally spaced in ξ = ln(M + offset).

    Why this basis: it is smooth everywhere (the NLP differentiates it twice), it is a partition of unity (a
    constant correction is represented exactly, and beyond the last knot the function stays at the last
    coefficient: the estimate persists into the Mach range not flown yet rather than falling back to zero),
    and the log spacing puts the knots closest where axial-force curves change fastest, through the
    transonic drag rise (ΔM ≈ 0.25 at M 1, ≈ 1.5 at M 8 with the defaults).

    Why a nominal Mach (one speed of sound, 300 m/s, the tropopause's 295 to the stratopause's 330): the true
    Mach number needs the speed of sound at each node, an interpolant that doubled the cost of the correction
    in the NLP (measured: +11 ms per IPOPT iteration against +8.5 ms for the basis itself). The correction is
    learnt and used along the same ascent, so it only has to be a function of something the ascent maps one
    to one onto Mach; 300 m/s puts the knots' transonic spacing where the drag rise is flown (9–12 km).

    first, last : nominal Mach of the first and last knot; spacing : knot spacing in ξ (the knots are spread
    evenly between the two, so the actual spacing is within half a knot of this); width : w as a multiple of
    the spacing; offset : of the log warp.
    """

    first: float = 0.2
    last: float = 8.0
    spacing: float = 0.12
    width: float = 1.0
    offset: float = 0.7
    speed_of_sound: float = 300.0

    @property
    def knots_xi(self) -> np.ndarray:
        return _basis_geometry(self).knots_xi.copy()

    @property
    def knots_mach(self) -> np.ndarray:
        """The knots as nominal Mach numbers."""
        return np.exp(self.knots_xi) - self.offset

    @property
    def size(self) -> int:
        return len(_basis_geometry(self).weights)

    def _xi_from_centre(self, mach, ops):
        """(ξ − ξ_c) / w² · Δ and the Gaussian width w, with ξ_c the middle knot and Δ the actual spacing. Mach is
        clamped to [0, last + 3 widths] first: beyond it the basis is flat to rounding, and the clamp keeps the
        exponentials away from overflow at orbital speeds."""
        geometry = _basis_geometry(self)
        xi = ops.log(ops.fmin(ops.fmax(mach, 0.0), geometry.mach_clamp) + self.offset)
        return (xi - geometry.centre_xi) * geometry.delta / (geometry.width * geometry.width), geometry.delta, \
            geometry.width

    def _weights(self, delta: float, w: float) -> list[float]:
        return list(_basis_geometry(self).weights)

    def values(self, mach, ops=None) -> list:
        """[φ_0(M), …, φ_{K−1}(M)] (floats, numpy arrays or CasADi expressions)."""
        ops = ops or ops_for(mach)
        exponent, delta, w = self._xi_from_centre(mach, ops)
        centre = self.size // 2
        # g_k ∝ exp(−½ η_k²/w²) · exp(η η_k / w²) with η = ξ − ξ_c, η_k = (k − c) Δ (the common factor cancels)
        g = [weight * ops.exp((k - centre) * exponent) for k, weight in enumerate(self._weights(delta, w))]
        total = g[0]
        for term in g[1:]:
            total = total + term
        return [term / total for term in g]

    def evaluate(self, coefficients, mach, ops=None):
        """Σ c_k φ_k(M), as the ratio of two polynomials in B = exp((ξ − ξ_c) Δ / w²) (Horner): one exponential
        instead of K, for the NLP (the same function as :meth:`values`, to rounding)."""
        ops = ops or ops_for(mach, *coefficients)
        exponent, delta, w = self._xi_from_centre(mach, ops)
        weights = self._weights(delta, w)
        base = ops.exp(exponent)
        numerator, denominator = coefficients[-1] * weights[-1], weights[-1]
        for c, weight in zip(reversed(coefficients[:-1]), reversed(weights[:-1])):
            numerator = numerator * base + c * weight
            denominator = denominator * base + weight
        return numerator / denominator


class _BasisGeometry(NamedTuple):
    knots_xi: np.ndarray
    delta: float
    width: float
    mach_clamp: float
    centre_xi: float
    weights: tuple


@functools.lru_cache(maxsize=32)
def _basis_geometry(basis: MachBasis) -> _BasisGeometry:
    """The knots and the constants derived from them, once per basis: the guidance predictions evaluate the
    basis some 10^4 times a flight, and rebuilding the knots each time was a third of their cost."""
    lo, hi = math.log(basis.first + basis.offset), math.log(basis.last + basis.offset)
    count = int(round((hi - lo) / basis.spacing)) + 1
    knots = np.linspace(lo, hi, count)
    knots.setflags(write=False)
    delta = float(knots[1] - knots[0])
    w = basis.width * delta
    centre = count // 2
    weights = tuple(math.exp(-0.5 * ((k - centre) * delta / w) ** 2) for k in range(count))
    return _BasisGeometry(knots, delta, w, math.exp(float(knots[-1]) + 3.0 * w) - basis.offset,
                          float(knots[centre]), weights)


class AxialCorrectedAerodynamics:
    """``base`` aerodynamics with the axial force coefficient C_A = −C_Bx raised by δC_A(M) = Σ c_k φ_k(M)
    (``basis``, ``corrections`` c_k: floats or CasADi symbols; M the basis' nominal Mach |V_B| / a_ref). Normal
    and side force are ``base``'s. Why only C_A: along the flight path it is the axial force that costs
    propellant (docs/realtime.md: the table's C_A alone recovers nearly all of what the whole table does), and
    it is what a velocity residual along the body axis observes."""

    def __init__(self, base, corrections, basis: MachBasis = MachBasis()):
        if len(corrections) != basis.size:
            raise ValueError(f"{len(corrections)} corrections for a {basis.size}-knot Mach basis")
        self.base, self.basis, self.corrections = base, basis, tuple(corrections)
        self.reference_area = base.reference_area
        self.uses_mach = base.uses_mach

    def nominal_mach(self, vbx, vby, vbz, ops=None):
        ops = ops or ops_for(vbx, vby, vbz)
        return ops.sqrt(vbx * vbx + vby * vby + vbz * vbz) / self.basis.speed_of_sound

    def axial_correction(self, nominal_mach, ops=None):
        """δC_A at nominal Mach ``nominal_mach``."""
        return self.basis.evaluate(self.corrections, nominal_mach, ops)

    def body_coefficients(self, vbx, vby, vbz, mach=None, ops=None):
        cbx, cby, cbz = self.base.body_coefficients(vbx, vby, vbz, mach, ops=ops)
        return cbx - self.axial_correction(self.nominal_mach(vbx, vby, vbz, ops), ops), cby, cbz


__all__ = ["AeroTable", "AxialCorrectedAerodynamics", "MachBasis", "SimplifiedAerodynamics",
           "SmoothTabularAerodynamics", "TabularAerodynamics"]
