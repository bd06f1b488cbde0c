"""Atmosphere models: Rea's exponential model (App. C.1), the U.S. Standard Atmosphere 1976 (exact, numpy)
and a C^2-smooth CasADi B-spline of the latter for the guidance NLP.

Altitude convention: every model takes the *geometric* altitude h [m] above the spherical planet surface,
h = |R| - R_P (R_P = 6371 km for Rea's Earth). The 1976 standard's own geopotential conversion
(r0 = 6356.766 km) is used inside the standard only, as the standard defines it.

Rea (2001) App. C.2 used a "temperature-based" layered atmosphere from Anderson, *Introduction to Flight*
(1989); its equations are not in the thesis. The 1976 standard is the documented substitute (see
docs/models.md): below 86 km the two differ only by Anderson's rounded constants (T0 288.16 K, R 287 J/kg/K,
g0 9.80 m/s^2) at the 0.1 % level.

Thesis link: density and speed of sound are what the 3-D model uses (Rea §6.6.13: q = 1/2 rho V_rel^2,
eq. 6.80; Mach = |V_rel| / a, eq. 6.91); pressure and temperature are provided for back-pressure or heating
extensions.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ._ops import ops_for
from .data import ussa1976_upper

# --- U.S. Standard Atmosphere 1976 defining constants (NOAA-S/T 76-1562, Tables 2-4) -----------------------
USSA_G0 = 9.80665
"""g0' [m^2/(s^2 m')]: standard gravity defining the geopotential metre (USSA 1976)."""
USSA_R_STAR = 8314.32
"""R* [J/(kmol K)]: universal gas constant as defined by USSA 1976 (not the CODATA value)."""
USSA_M0 = 28.9644
"""M0 [kg/kmol]: sea-level mean molecular weight of air (USSA 1976)."""
USSA_R0 = 6_356_766.0
"""r0 [m]: effective Earth radius of the USSA 1976 geopotential conversion H = r0 z / (r0 + z)."""
USSA_GAMMA = 1.4
"""gamma: ratio of specific heats of air (USSA 1976 eq. 50)."""
USSA_T0 = 288.15
"""T0 [K]: sea-level temperature."""
USSA_P0 = 101_325.0
"""P0 [Pa]: sea-level pressure."""

# Defining layer table below 86 km (geometric) = 84.852 km geopotential: (base H [m'], lapse L [K/m']).
_LAYER_BASE_H = (0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)
_LAYER_LAPSE = (-0.0065, 0.0, 0.0010, 0.0028, 0.0, -0.0028, -0.0020)
LOWER_TOP_ALTITUDE = 86_000.0
"""Geometric altitude [m] (= 84.852 km geopotential) where the layer formulas end and the table starts."""

# Ratio M/M0 from 80 to 86 km geometric, 0.5 km steps (USSA 1976 Table 8): kinetic T = T_M * M/M0.
_MW_RATIO_Z0 = 80_000.0
_MW_RATIO_DZ = 500.0
_MW_RATIO = (1.0, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786,
             0.999741, 0.999694, 0.999641, 0.999579)

# Kinetic-temperature profile above 86 km (USSA 1976 eqs. 25-31), geometric altitudes.
_T7 = 186.8673  # K, isothermal 86-91 km
_Z8, _Z9, _Z10 = 91_000.0, 110_000.0, 120_000.0
_TC, _A_ELL, _a_ELL = 263.1905, -76.3232, -19_942.9  # K, K, m (elliptical 91-110 km)
_L9 = 0.012  # K/m (110-120 km)
_T9, _T10, _T_INF = 240.0, 360.0, 1000.0
_LAMBDA = _L9 / (_T_INF - _T10)  # 1/m


def _layer_bases():
    """Base molecular temperature and pressure of each layer, chained by continuity from sea level."""
    temps, pressures = [USSA_T0], [USSA_P0]
    k = USSA_G0 * USSA_M0 / USSA_R_STAR
    for i in range(len(_LAYER_BASE_H) - 1):
        dh = _LAYER_BASE_H[i + 1] - _LAYER_BASE_H[i]
        t_b, p_b, lapse = temps[-1], pressures[-1], _LAYER_LAPSE[i]
        if lapse == 0.0:
            t_next, p_next = t_b, p_b * math.exp(-k * dh / t_b)
        else:
            t_next = t_b + lapse * dh
            p_next = p_b * (t_b / t_next) ** (k / lapse)
        temps.append(t_next)
        pressures.append(p_next)
    return tuple(temps), tuple(pressures)


_LAYER_BASE_TM, _LAYER_BASE_P = _layer_bases()
_K_HYDRO = USSA_G0 * USSA_M0 / USSA_R_STAR  # g0 M0 / R*  [K/m']
_R_AIR = USSA_R_STAR / USSA_M0  # J/(kg K), 287.053


class AtmosphereState(NamedTuple):
    """Atmospheric properties at one altitude (or arrays of them)."""

    temperature: float
    """Kinetic temperature [K]."""
    pressure: float
    """Pressure [Pa]."""
    density: float
    """Density [kg/m^3]."""
    speed_of_sound: float
    """Speed of sound [m/s] (USSA 1976 eq. 50 below 86 km; sqrt(gamma p / rho) above, see module doc)."""


def _kinetic_temperature_upper(z: float) -> float:
    """USSA 1976 kinetic temperature [K] for 86 km <= z (geometric, m)."""
    if z < _Z8:
        return _T7
    if z < _Z9:
        x = (z - _Z8) / _a_ELL
        return _TC + _A_ELL * math.sqrt(max(0.0, 1.0 - x * x))
    if z < _Z10:
        return _T9 + _L9 * (z - _Z9)
    xi = (z - _Z10) * (USSA_R0 + _Z10) / (USSA_R0 + z)
    return _T_INF - (_T_INF - _T10) * math.exp(-_LAMBDA * xi)


def _hermite_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Slopes of the parabola through each three neighbouring points (one-sided at the ends): gives a C^1,
    third-order-accurate cubic Hermite interpolant of smooth data."""
    dx = np.diff(x)
    secant = np.diff(y) / dx
    slopes = np.empty_like(y)
    slopes[1:-1] = (dx[1:] * secant[:-1] + dx[:-1] * secant[1:]) / (dx[1:] + dx[:-1])
    slopes[0], slopes[-1] = secant[0], secant[-1]
    return slopes


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """Rea (2001) App. C.1: rho = rho0 exp(-h / H), used by the Goddard (Ch. 3) and 2-D launch (Ch. 4-5)
    problems. Density only (those problems need no Mach number).

    Attributes
    ----------
    surface_density:
        rho0 [kg/m^3] (eq. C.1: 1.225).
    scale_height:
        H [m] (eq. C.1: 8500; beta = 1/H).
    """

    surface_density: float = 1.225
    scale_height: float = 8500.0

    def density(self, altitude, ops=None):
        """rho(h) [kg/m^3] for geometric altitude h [m]; floats, arrays or CasADi symbols."""
        ops = ops or ops_for(altitude)
        return self.surface_density * ops.exp(-altitude / self.scale_height)

    def density_gradient(self, altitude, ops=None):
        """d rho / d h = -rho / H [kg/m^4] (eq. C.5)."""
        return -self.density(altitude, ops) / self.scale_height


@dataclass(frozen=True, eq=False)
class UsStandardAtmosphere1976:
    """U.S. Standard Atmosphere 1976, numpy/float evaluation ("truth" model).

    * -5 km ... 86 km: the standard's defining layer formulas, exact (molecular-scale temperature T_M linear
      in geopotential altitude, hydrostatic pressure, rho = p M0 / (R* T_M), a = sqrt(gamma R* T_M / M0),
      kinetic T = T_M M/M0 with the tabulated 80-86 km molecular-weight ratio). Below -5 km the lowest
      layer's formula is continued.
    * 86 km ... 1000 km: kinetic temperature from the standard's closed-form profile (eqs. 25-31); ln p and
      ln rho by C^1 cubic Hermite interpolation of the table in :mod:`.data.ussa1976_upper` (0.5-10 km
      spacing, equal to the standard's published Table I at its anchor altitudes; see that module's
      generator). Speed of sound sqrt(gamma p / rho) there (the standard defines it only below 86 km; this
      equals sqrt(gamma R* T / M) and is continuous at 86 km; aerodynamics is negligible there anyway).
    * above 1000 km: exponential tail, ln p and ln rho continued linearly with the last table slope
      (scale heights about 250 km and 290 km), T = 1000 K.

    Every method takes floats (fast scalar path, no numpy calls) or numpy arrays (vectorised).
    """

    _z_upper: tuple = field(default=ussa1976_upper.ALTITUDE_M, repr=False)

    def __post_init__(self):
        z = np.asarray(self._z_upper, dtype=float)
        ln_p = np.asarray(ussa1976_upper.LOG_PRESSURE_PA, dtype=float)
        ln_rho = np.asarray(ussa1976_upper.LOG_DENSITY_KG_M3, dtype=float)
        object.__setattr__(self, "_za", z)
        object.__setattr__(self, "_lnp", ln_p)
        object.__setattr__(self, "_lnr", ln_rho)
        object.__setattr__(self, "_dlnp", _hermite_slopes(z, ln_p))
        object.__setattr__(self, "_dlnr", _hermite_slopes(z, ln_rho))
        # Python lists for the scalar path (list indexing is much faster than numpy scalar indexing).
        for name in ("_za", "_lnp", "_lnr", "_dlnp", "_dlnr"):
            object.__setattr__(self, name + "_l", getattr(self, name).tolist())

    @property
    def top_altitude(self) -> float:
        """Highest tabulated altitude [m] (1000 km); the exponential tail starts here."""
        return self._za_l[-1]

    # -- scalar path -------------------------------------------------------------------------------------
    def _lower_scalar(self, z: float):
        """(T_M, p, rho) below 86 km for a float geometric altitude z [m]."""
        h = USSA_R0 * z / (USSA_R0 + z)
        i = bisect.bisect_right(_LAYER_BASE_H, h) - 1
        if i < 0:
            i = 0
        t_b, p_b, lapse, h_b = _LAYER_BASE_TM[i], _LAYER_BASE_P[i], _LAYER_LAPSE[i], _LAYER_BASE_H[i]
        if lapse == 0.0:
            t_m = t_b
            p = p_b * math.exp(-_K_HYDRO * (h - h_b) / t_b)
        else:
            t_m = t_b + lapse * (h - h_b)
            p = p_b * (t_b / t_m) ** (_K_HYDRO / lapse)
        return t_m, p, p / (_R_AIR * t_m)

    def _upper_scalar(self, z: float):
        """(ln p, ln rho) for a float geometric altitude z >= 86 km."""
        za = self._za_l
        if z >= za[-1]:
            dz = z - za[-1]
            return self._lnp_l[-1] + self._dlnp_l[-1] * dz, self._lnr_l[-1] + self._dlnr_l[-1] * dz
        i = bisect.bisect_right(za, z) - 1
        h = za[i + 1] - za[i]
        s = (z - za[i]) / h
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        lnp = h00 * self._lnp_l[i] + h * h10 * self._dlnp_l[i] + h01 * self._lnp_l[i + 1] + h * h11 * self._dlnp_l[i + 1]
        lnr = h00 * self._lnr_l[i] + h * h10 * self._dlnr_l[i] + h01 * self._lnr_l[i + 1] + h * h11 * self._dlnr_l[i + 1]
        return lnp, lnr

    def density_and_speed_of_sound_scalar(self, z: float):
        """(rho [kg/m^3], a [m/s]) at one float altitude: the truth simulator's per-step call."""
        if z < LOWER_TOP_ALTITUDE:
            t_m, _, rho = self._lower_scalar(z)
            return rho, math.sqrt(USSA_GAMMA * _R_AIR * t_m)
        lnp, lnr = self._upper_scalar(z)
        return math.exp(lnr), math.sqrt(USSA_GAMMA * math.exp(lnp - lnr))

    def _properties_scalar(self, z: float) -> AtmosphereState:
        if z < LOWER_TOP_ALTITUDE:
            t_m, p, rho = self._lower_scalar(z)
            ratio = 1.0
            if z > _MW_RATIO_Z0:
                u = (z - _MW_RATIO_Z0) / _MW_RATIO_DZ
                j = min(int(u), len(_MW_RATIO) - 2)
                ratio = _MW_RATIO[j] + (u - j) * (_MW_RATIO[j + 1] - _MW_RATIO[j])
            return AtmosphereState(t_m * ratio, p, rho, math.sqrt(USSA_GAMMA * _R_AIR * t_m))
        lnp, lnr = self._upper_scalar(z)
        t = _kinetic_temperature_upper(z) if z < self.top_altitude else _T_INF
        return AtmosphereState(t, math.exp(lnp), math.exp(lnr), math.sqrt(USSA_GAMMA * math.exp(lnp - lnr)))

    # -- public, scalar or array ---------------------------------------------------------------------------
    def properties(self, altitude) -> AtmosphereState:
        """Temperature [K], pressure [Pa], density [kg/m^3] and speed of sound [m/s] at geometric altitude
        ``altitude`` [m] (float or array)."""
        if np.ndim(altitude) == 0:
            return self._properties_scalar(float(altitude))
        z = np.asarray(altitude, dtype=float)
        out = np.array([self._properties_scalar(v) for v in z.ravel()]).T.reshape((4,) + z.shape)
        return AtmosphereState(*out)

    def density(self, altitude):
        """Density [kg/m^3] at geometric altitude [m] (float or array)."""
        return self.properties(altitude).density

    def pressure(self, altitude):
        """Pressure [Pa] at geometric altitude [m] (float or array)."""
        return self.properties(altitude).pressure

    def temperature(self, altitude):
        """Kinetic temperature [K] at geometric altitude [m] (float or array)."""
        return self.properties(altitude).temperature

    def speed_of_sound(self, altitude):
        """Speed of sound [m/s] at geometric altitude [m] (float or array)."""
        return self.properties(altitude).speed_of_sound


def smooth_atmosphere_grid() -> np.ndarray:
    """Altitude knots [m] of :class:`SmoothAtmosphere`: 250 m from -2 km to 86 km, refined to 50 m within
    1.5 km of each layer boundary (where the exact model has kinks in T and in d ln rho/dh, which an
    interpolating spline smooths over a few knots), 500 m to 130 km, 2 km to 300 km, 10 km to 1000 km."""
    layer_bases = [USSA_R0 * h / (USSA_R0 - h) for h in _LAYER_BASE_H[1:]] + [LOWER_TOP_ALTITUDE]
    near_kinks = [np.arange(z - 1_500.0, z + 1_500.0, 50.0) for z in layer_bases]
    return np.unique(np.concatenate(near_kinks + [
        np.arange(-2_000.0, 86_000.0, 250.0),
        np.arange(86_000.0, 130_000.0, 500.0),
        np.arange(130_000.0, 300_000.0, 2_000.0),
        np.arange(300_000.0, 1_000_000.0 + 1.0, 10_000.0),
    ]))


class SmoothAtmosphere:
    """C^2 CasADi model of an atmosphere for the guidance NLP: cubic B-spline interpolants (CasADi
    ``interpolant(..., 'bspline')``) of ln rho, ln p and a versus geometric altitude, fitted through the exact
    model at :func:`smooth_atmosphere_grid`.

    Why logs: rho spans 15 decades; a spline of ln rho keeps the relative error uniform and rho > 0.
    Outside the grid, ln rho and ln p continue linearly with the end slopes (exponential tails, C^1 at the
    joints; IPOPT iterates may stray there), and a is held at its end values.

    Accuracy against :class:`UsStandardAtmosphere1976` (tests/models/test_atmosphere.py measures it):
    max relative error 1.8e-4 in density (at the 11 km tropopause kink), 8.3e-5 in pressure, 9.1e-5 in
    speed of sound, 0-1000 km.

    Calls accept CasADi symbols (returns expressions; 1 x N rows are mapped elementwise) or numbers/arrays
    (returns numpy values).
    """

    def __init__(self, exact: UsStandardAtmosphere1976 | None = None, grid: np.ndarray | None = None):
        import casadi as ca

        self.exact = exact or UsStandardAtmosphere1976()
        self.grid = smooth_atmosphere_grid() if grid is None else np.asarray(grid, dtype=float)
        state = self.exact.properties(self.grid)
        self._ln_rho = ca.interpolant("ln_rho", "bspline", [self.grid], np.log(state.density))
        self._ln_p = ca.interpolant("ln_p", "bspline", [self.grid], np.log(state.pressure))
        self._a = ca.interpolant("a", "bspline", [self.grid], state.speed_of_sound)
        self.h_min, self.h_max = float(self.grid[0]), float(self.grid[-1])
        h = ca.MX.sym("h")
        slope = ca.Function("slope", [h], [ca.jacobian(self._ln_rho(h), h), ca.jacobian(self._ln_p(h), h)])
        lo, hi = slope(self.h_min), slope(self.h_max)
        self._ln_rho_slopes = (float(lo[0]), float(hi[0]))
        self._ln_p_slopes = (float(lo[1]), float(hi[1]))

    def _extended(self, spline, slopes, altitude):
        import casadi as ca

        clamped = ca.fmin(ca.fmax(altitude, self.h_min), self.h_max)
        below = ca.fmin(altitude - self.h_min, 0.0)
        above = ca.fmax(altitude - self.h_max, 0.0)
        return spline(clamped) + slopes[0] * below + slopes[1] * above

    def _evaluate(self, expression_of, altitude):
        if type(altitude).__module__.startswith("casadi"):
            return expression_of(altitude)
        import casadi as ca

        values = np.asarray(altitude, dtype=float)
        out = np.array(ca.DM(expression_of(ca.DM(values.reshape(1, -1))))).reshape(values.shape)
        return float(out) if out.ndim == 0 else out

    def log_density(self, altitude):
        """ln(rho / 1 kg m^-3) at geometric altitude [m]."""
        return self._evaluate(lambda h: self._extended(self._ln_rho, self._ln_rho_slopes, h), altitude)

    def density(self, altitude):
        """Density [kg/m^3] at geometric altitude [m]."""
        import casadi as ca

        return self._evaluate(lambda h: ca.exp(self._extended(self._ln_rho, self._ln_rho_slopes, h)), altitude)

    def pressure(self, altitude):
        """Pressure [Pa] at geometric altitude [m]."""
        import casadi as ca

        return self._evaluate(lambda h: ca.exp(self._extended(self._ln_p, self._ln_p_slopes, h)), altitude)

    def speed_of_sound(self, altitude):
        """Speed of sound [m/s] at geometric altitude [m] (held constant outside the grid)."""
        import casadi as ca

        return self._evaluate(lambda h: self._a(ca.fmin(ca.fmax(h, self.h_min), self.h_max)), altitude)


class DensityScaledAtmosphere:
    """``base`` with its density multiplied by ``scale`` (a density dispersion, e.g. ±10 %); pressure and speed
    of sound unchanged. Generic: works on CasADi symbols, numpy arrays and floats, like ``base``. The planning
    problems use it to pose the open-loop optimum of a dispersed truth model (flight/reference.py)."""

    def __init__(self, base, scale):
        # a number, or a CasADi symbol: the guidance NLPs take the air's scale as a runtime parameter
        self.base, self.scale = base, (float(scale) if isinstance(scale, (int, float)) else scale)

    def density(self, altitude):
        return self.base.density(altitude) * self.scale

    def pressure(self, altitude):
        return self.base.pressure(altitude)

    def speed_of_sound(self, altitude):
        return self.base.speed_of_sound(altitude)

    def density_and_speed_of_sound_scalar(self, altitude: float):
        rho, sound = self.base.density_and_speed_of_sound_scalar(altitude)
        return rho * self.scale, sound
