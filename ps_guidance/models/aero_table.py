"""The closed-form generator of the generic axisymmetric launcher aerodynamic table shipped in
:mod:`ps_guidance.models.data.generic_launcher_aero` ([ours]; Rea 2001 used a table from "a generic
axisymmetric vehicle" but does not give it, §6.6.11).

The shipped data is the product of :func:`build_generic_launcher_table`; tests check they agree, and a
real vehicle's table can replace the data module without touching this generator.

Model (component build-up for slender bodies of revolution, Allen & Perkins / Jorgensen form)
-----------------------------------------------------------------------------------------------
Vehicle: a blunt cylinder with a conical/ogive nose, reference area A_ref = 61 m^2 (Rea Table 7.3, i.e.
diameter 8.81 m), length 40 m (fineness L/d = 4.5), planform area A_p = L d = 352.5 m^2. Coefficients are
referred to A_ref, axes: C_A along -body X, C_N in the crossflow plane, opposing the crossflow.

* Axial force, C_A(M, a) = C_A0(M) cos(a) |cos(a)|  (Jorgensen's cos^2 law; the sign change past 90 deg is
  base-first flow; C^1 at 90 deg). C_A0(M) is a typical launcher zero-lift axial-force curve (total,
  power-off base drag included): flat 0.30 subsonic, transonic drag rise starting near M 0.8 to a peak
  0.75 at M 1.1, then decaying like a supersonic wave-drag curve to 0.28 at M 8-10 (cf. Saturn-class and
  Ariane-class published C_A curves: subsonic 0.25-0.35, peak 0.6-0.9 at M 1.0-1.3).
* Normal force, C_N(M, a) = C_Na(M) sin(2a)/2 cos(a/2) + eta C_dc(M sin a) (A_p/A_ref) sin^2(a):
  potential (slender-body) term with slope C_Na at a = 0, plus Allen's viscous crossflow term.
  C_Na(M) [per rad]: 2.6 subsonic rising to 3.5 at M 1.1 (transonic peak of the nose/flare lift) and falling
  to 2.1 hypersonic; same order as Rea's simplified slope 4/rad (Table 7.3).
  eta = 0.62 (finite-length crossflow factor for L/d ~ 4.5, Jorgensen); C_dc = crossflow drag of a circular
  cylinder vs crossflow Mach M_c = M sin a: 1.2 subcritical, peak ~1.8 near M_c = 1, 4/3 (Newtonian) at high
  M_c.

Validity: trend-level, for simulation dispersions and NLP robustness tests; not a vehicle database.
"""
from __future__ import annotations

import numpy as np

REFERENCE_AREA = 61.0
"""A_ref [m^2] (Rea Table 7.3)."""
LENGTH = 40.0
"""Body length [m] [ours]."""
DIAMETER = float(np.sqrt(4.0 * REFERENCE_AREA / np.pi))
"""Body diameter [m] from A_ref = pi d^2 / 4 (8.813 m)."""
PLANFORM_RATIO = LENGTH * DIAMETER / REFERENCE_AREA
"""A_p / A_ref (planform over reference area)."""
CROSSFLOW_EFFICIENCY = 0.62
"""eta, finite-length crossflow factor [ours, Jorgensen's tabulation for L/d ~ 4.5]."""

MACH_GRID = (0.0, 0.3, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.3, 1.5, 1.75, 2.0, 2.5,
             3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 10.0)
"""Mach numbers of the table (dense through the transonic rise)."""
ALPHA_TOTAL_GRID_DEG = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 25.0, 30.0,
                        35.0, 40.0, 45.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 130.0, 140.0,
                        150.0, 160.0, 170.0, 175.0, 180.0)
"""Total angles of attack [deg] of the table: 0-180 deg so that any attitude an NLP iterate takes is covered."""

_C_A0 = (0.30, 0.30, 0.30, 0.30, 0.31, 0.34, 0.37, 0.43, 0.53, 0.64, 0.72, 0.75, 0.74, 0.71, 0.63, 0.56, 0.50,
         0.43, 0.38, 0.35, 0.33, 0.30, 0.29, 0.28, 0.28)
_C_N_ALPHA = (2.60, 2.60, 2.62, 2.65, 2.70, 2.80, 2.88, 3.00, 3.15, 3.30, 3.42, 3.50, 3.45, 3.35, 3.15, 2.98,
              2.85, 2.65, 2.50, 2.42, 2.35, 2.25, 2.20, 2.12, 2.10)


def zero_lift_axial_coefficient(mach) -> np.ndarray:
    """C_A0(M) (piecewise linear between the tabulated Mach numbers, constant beyond M 10)."""
    return np.interp(mach, MACH_GRID, _C_A0)


def normal_force_slope(mach) -> np.ndarray:
    """C_Na(M) [1/rad] at zero angle of attack."""
    return np.interp(mach, MACH_GRID, _C_N_ALPHA)


def crossflow_drag_coefficient(crossflow_mach) -> np.ndarray:
    """C_dc(M_c) of a circular cylinder: 1.2 subcritical, ~1.8 near M_c = 1, -> 4/3 hypersonic."""
    mc = np.asarray(crossflow_mach, dtype=float)
    return 1.2 + 0.6 * np.exp(-(((mc - 1.0) / 0.4) ** 2)) + 0.1333 * (1.0 - np.exp(-mc * mc))


def build_generic_launcher_table():
    """(mach, alpha_total_deg, C_A, C_N) with C_A, C_N of shape (len(mach), len(alpha))."""
    mach = np.asarray(MACH_GRID)
    alpha = np.radians(np.asarray(ALPHA_TOTAL_GRID_DEG))
    m, a = np.meshgrid(mach, alpha, indexing="ij")
    cos_a = np.cos(a)
    c_a = zero_lift_axial_coefficient(m) * cos_a * np.abs(cos_a)
    c_n = (normal_force_slope(m) * 0.5 * np.sin(2.0 * a) * np.cos(0.5 * a)
           + CROSSFLOW_EFFICIENCY * crossflow_drag_coefficient(m * np.sin(a)) * PLANFORM_RATIO * np.sin(a) ** 2)
    c_n[:, 0] = 0.0   # exact zeros where sin a = 0 (avoid 1e-17 round-off in the data)
    c_n[:, -1] = 0.0
    return mach, np.asarray(ALPHA_TOTAL_GRID_DEG), np.round(c_a, 6), np.round(c_n, 6)


def write_data_module() -> str:
    """Python source of :mod:`.data.generic_launcher_aero` (run this module to print it)."""
    mach, alpha, c_a, c_n = build_generic_launcher_table()

    def rows(table):
        return "(\n" + "".join("    (" + ", ".join(f"{v:.6f}" for v in row) + "),\n" for row in table) + ")"

    return (
        '"""Generic axisymmetric launcher aerodynamic table (generated by ps_guidance.models.aero_table;\n'
        'see its docstring for the model and rationale). Rows: Mach; columns: total angle of attack."""\n\n'
        "REFERENCE_AREA_M2 = 61.0\n"
        '"""Reference area of the coefficients [m^2] (Rea Table 7.3)."""\n'
        f"MACH = ({', '.join(f'{v:g}' for v in mach)},)\n"
        f"ALPHA_TOTAL_DEG = ({', '.join(f'{v:g}' for v in alpha)},)\n"
        f"AXIAL_FORCE_COEFFICIENT = {rows(c_a)}\n"
        '"""C_A[i][j] at MACH[i], ALPHA_TOTAL_DEG[j] (positive = force towards body -X)."""\n'
        f"NORMAL_FORCE_COEFFICIENT = {rows(c_n)}\n"
        '"""C_N[i][j] (positive = force opposing the crossflow)."""\n'
    )


if __name__ == "__main__":
    print(write_data_module(), end="")
