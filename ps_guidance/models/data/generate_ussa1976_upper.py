"""Regenerate :mod:`ps_guidance.models.data.ussa1976_upper` (developer tool, not imported by the package).

Why a table: above 86 km the U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335) defines
pressure and density through the diffusive integration of six species' number densities; there is no layer
formula. We tabulate it once:

1. the shape between anchors comes from the ``ussa1976`` package (v0.3.4, a full implementation of the
   standard's upper-atmosphere integration), evaluated on a 100 m grid;
2. that package differs from the standard's own published Table I by up to 6 % in density (400-500 km) and
   6 % in pressure (about 400 km), smoothly in altitude, so a cubic spline in altitude through the log-ratio
   (published / package) at the published anchor altitudes below is added to ln p and ln rho. The result
   equals the published values at the anchors and follows the package's physics in between.

Anchors: U.S. Standard Atmosphere 1976, Table I (geometric altitude), 86-1000 km.

Run: ``python -m ps_guidance.models.data.generate_ussa1976_upper > ps_guidance/models/data/ussa1976_upper.py``
(needs ``pip install ussa1976==0.3.4 scipy``).
"""
from __future__ import annotations

import numpy as np

# (geometric altitude [km], pressure [Pa], density [kg/m^3]) from USSA 1976 Table I.
PUBLISHED_ANCHORS = (
    (86.0, 3.7338e-1, 6.958e-6),
    (91.0, 1.5381e-1, 2.860e-6),
    (100.0, 3.2011e-2, 5.604e-7),
    (110.0, 7.1042e-3, 9.708e-8),
    (120.0, 2.5382e-3, 2.222e-8),
    (130.0, 1.2505e-3, 8.152e-9),
    (150.0, 4.5422e-4, 2.076e-9),
    (160.0, 3.0394e-4, 1.233e-9),
    (200.0, 8.4736e-5, 2.541e-10),
    (300.0, 8.7704e-6, 1.916e-11),
    (400.0, 1.4518e-6, 2.803e-12),
    (500.0, 3.0236e-7, 5.215e-13),
    (600.0, 8.2130e-8, 1.137e-13),
    (700.0, 3.1908e-8, 3.070e-14),
    (800.0, 1.7036e-8, 1.136e-14),
    (900.0, 1.0873e-8, 5.759e-15),
    (1000.0, 7.5138e-9, 3.561e-15),
)


def output_grid_km() -> np.ndarray:
    """Tabulation altitudes [km]: 0.5 km to 130 km, 2 km to 300 km, 10 km to 1000 km."""
    return np.unique(np.concatenate([np.arange(86.0, 130.0, 0.5), np.arange(130.0, 300.0, 2.0),
                                     np.arange(300.0, 1000.0 + 1e-9, 10.0)]))


def main() -> None:
    import ussa1976
    from scipy.interpolate import CubicSpline

    z_fine = np.arange(0.0, 1_000_001.0, 100.0)
    ds = ussa1976.compute(z=z_fine, variables=["p", "rho"])
    anchors = np.array(PUBLISHED_ANCHORS)
    idx = np.rint(anchors[:, 0] * 10).astype(int)
    log_ratio_p = np.log(anchors[:, 1] / ds.p.values[idx])
    log_ratio_rho = np.log(anchors[:, 2] / ds.rho.values[idx])
    corr_p = CubicSpline(anchors[:, 0], log_ratio_p, bc_type="natural")
    corr_rho = CubicSpline(anchors[:, 0], log_ratio_rho, bc_type="natural")
    z_out = output_grid_km()
    j = np.rint(z_out * 10).astype(int)
    ln_p = np.log(ds.p.values[j]) + corr_p(z_out)
    ln_rho = np.log(ds.rho.values[j]) + corr_rho(z_out)
    print('"""USSA 1976 pressure and density, 86-1000 km geometric altitude (generated; do not edit).')
    print()
    print("Made by generate_ussa1976_upper.py (see its docstring for the method and sources).")
    print('"""')
    print("ALTITUDE_M = (" + ", ".join(f"{z * 1000.0:.1f}" for z in z_out) + ",)")
    print('"""Geometric altitude [m]."""')
    print("LOG_PRESSURE_PA = (" + ", ".join(f"{v:.10f}" for v in ln_p) + ",)")
    print('"""ln(pressure / 1 Pa)."""')
    print("LOG_DENSITY_KG_M3 = (" + ", ".join(f"{v:.10f}" for v in ln_rho) + ",)")
    print('"""ln(density / 1 kg m^-3)."""')


if __name__ == "__main__":
    main()
