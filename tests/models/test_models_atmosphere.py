"""US Standard Atmosphere 1976 (exact numpy model and smooth CasADi B-spline) and Rea's App. C.1 model."""
import math

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import ExponentialAtmosphere, SmoothAtmosphere, UsStandardAtmosphere1976
from ps_guidance.models.atmosphere import USSA_R0
from ps_guidance.models.data.generate_ussa1976_upper import PUBLISHED_ANCHORS

ATM = UsStandardAtmosphere1976()


def geometric(h_geopotential):
    return USSA_R0 * h_geopotential / (USSA_R0 - h_geopotential)


# U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), layer bases (geopotential km): T_M [K], p [Pa], rho.
LAYER_BASES = [
    (0.0, 288.15, 101325.0, 1.2250),
    (11.0, 216.65, 22632.06, 0.36392),
    (20.0, 216.65, 5474.889, 0.088035),
    (32.0, 228.65, 868.0187, 0.013225),
    (47.0, 270.65, 110.9063, 1.4275e-3),
    (51.0, 270.65, 66.93887, 8.6160e-4),
    (71.0, 214.65, 3.956420, 6.4211e-5),
]


@pytest.mark.parametrize("h_km, t_m, p, rho", LAYER_BASES)
def test_layer_bases_match_the_standard(h_km, t_m, p, rho):
    state = ATM.properties(geometric(h_km * 1e3))
    assert state.pressure == pytest.approx(p, rel=2e-6)
    assert state.density == pytest.approx(rho, rel=5e-5)  # table printed to 5 digits
    assert state.speed_of_sound == pytest.approx(math.sqrt(1.4 * 8314.32 / 28.9644 * t_m), rel=1e-12)


def test_sea_level_speed_of_sound_and_86km_kinetic_temperature():
    assert ATM.speed_of_sound(0.0) == pytest.approx(340.294, abs=1e-3)   # USSA 1976 Table I
    assert ATM.temperature(85_999.0) == pytest.approx(186.87, abs=0.01)  # T = T_M * M/M0 at 86 km
    assert ATM.temperature(86_000.0) == pytest.approx(186.8673, abs=1e-4)


@pytest.mark.parametrize("z_km, p, rho", PUBLISHED_ANCHORS)
def test_upper_atmosphere_equals_published_table(z_km, p, rho):
    state = ATM.properties(z_km * 1e3)
    assert state.pressure == pytest.approx(p, rel=1e-6)
    assert state.density == pytest.approx(rho, rel=1e-6)


def test_upper_temperature_profile_closed_form():
    # USSA 1976 Table I kinetic temperatures (K).
    for z_km, t in [(100, 195.08), (110, 240.00), (120, 360.00), (200, 854.56), (400, 995.83), (1000, 1000.0)]:
        assert ATM.temperature(z_km * 1e3) == pytest.approx(t, abs=0.01)


def test_continuity_at_86_km_and_monotone_density():
    below, above = ATM.properties(86_000.0 - 1e-6), ATM.properties(86_000.0 + 1e-6)
    assert above.density == pytest.approx(below.density, rel=2e-4)
    assert above.pressure == pytest.approx(below.pressure, rel=2e-4)
    assert above.speed_of_sound == pytest.approx(below.speed_of_sound, rel=1e-4)
    h = np.linspace(-2e3, 1.5e6, 3001)
    assert np.all(np.diff(ATM.density(h)) < 0)


def test_scalar_and_array_paths_agree():
    h = np.array([-1500.0, 0.0, 12_345.0, 55_555.0, 86_000.0, 123_456.0, 654_321.0, 1.2e6])
    arr = ATM.properties(h)
    for k, z in enumerate(h):
        rho, a = ATM.density_and_speed_of_sound_scalar(float(z))
        assert rho == arr.density[k] and a == arr.speed_of_sound[k]


def test_cross_check_against_ambiance_if_installed():
    ambiance = pytest.importorskip("ambiance")  # ICAO 1993 = USSA 1976 up to 80 km (independent implementation)
    h = np.linspace(-2000.0, 80_000.0, 50)
    ref = ambiance.Atmosphere(h)
    np.testing.assert_allclose(ATM.density(h), ref.density, rtol=1e-4)
    np.testing.assert_allclose(ATM.pressure(h), ref.pressure, rtol=1e-4)
    np.testing.assert_allclose(ATM.speed_of_sound(h), ref.speed_of_sound, rtol=1e-4)


@pytest.fixture(scope="module")
def smooth():
    return SmoothAtmosphere()


def test_smooth_model_accuracy(smooth):
    # Max relative error of the C^2 B-spline against the exact model, 0-1000 km, sampled every 10 m off the
    # knots (stated in docs/models.md): density 1.8e-4 (at the 11 km tropopause kink), pressure 8.3e-5
    # (near 1000 km), speed of sound 9.1e-5.
    h = np.linspace(0.0, 1.0e6, 100_001) + 7.3
    exact = ATM.properties(h)
    assert np.max(np.abs(smooth.density(h) / exact.density - 1)) < 2e-4
    assert np.max(np.abs(smooth.pressure(h) / exact.pressure - 1)) < 1e-4
    assert np.max(np.abs(smooth.speed_of_sound(h) / exact.speed_of_sound - 1)) < 1e-4


def test_smooth_model_is_c2_with_finite_derivatives(smooth):
    h = ca.MX.sym("h")
    expr = ca.log(smooth.density(h))
    d1 = ca.jacobian(expr, h)
    d2 = ca.jacobian(d1, h)
    a1 = ca.jacobian(smooth.speed_of_sound(h), h)
    a2 = ca.jacobian(a1, h)
    f = ca.Function("f", [h], [d1, d2, a1, a2])
    # across every knot: first and second derivatives continuous (no kinks for IPOPT)
    knots = smooth.grid[1:-1]
    eps = 1e-3
    left = np.array(f.map(knots.size)(knots - eps)).reshape(4, -1)
    right = np.array(f.map(knots.size)(knots + eps)).reshape(4, -1)
    assert np.all(np.isfinite(left)) and np.all(np.isfinite(right))
    scale = np.max(np.abs(left), axis=1, keepdims=True)
    assert np.max(np.abs(right[:2] - left[:2]) / scale[:2]) < 1e-3
    # finite beyond the grid (IPOPT iterates may go there) and tails continue the exponential decay
    for z in (-5e3, 2e6):
        vals = np.array([float(v) for v in f(z)])
        assert np.all(np.isfinite(vals))
    assert float(smooth.density(2.0e6)) < float(smooth.density(1.0e6))


def test_smooth_model_maps_over_rows(smooth):
    h = ca.SX.sym("h", 1, 4)
    f = ca.Function("rho", [h], [smooth.density(h)])
    z = np.array([[0.0, 10e3, 50e3, 120e3]])
    np.testing.assert_allclose(np.array(f(z)).ravel(), ATM.density(z.ravel()), rtol=3e-4)


def test_exponential_atmosphere_app_c1():
    atm = ExponentialAtmosphere()
    assert atm.density(0.0) == 1.225
    assert atm.density(8500.0) == pytest.approx(1.225 / math.e, rel=1e-15)
    assert atm.density_gradient(1000.0) == pytest.approx(-atm.density(1000.0) / 8500.0)
    h = ca.SX.sym("h")
    assert float(ca.Function("f", [h], [atm.density(h)])(3000.0)) == pytest.approx(atm.density(3000.0))


def test_density_scaled_atmosphere_scales_density_only(smooth):
    """A density dispersion (the planner's day-of-launch air, a dispersed truth's optimum): density times the
    scale on every path (CasADi symbol, array, the simulator's scalar call), pressure and sound unchanged."""
    from ps_guidance.models import DensityScaledAtmosphere
    thin = DensityScaledAtmosphere(smooth, 0.9)
    h = ca.SX.sym("h")
    f = ca.Function("rho", [h], [thin.density(h)])
    assert float(f(30e3)) == pytest.approx(0.9 * float(smooth.density(30e3)), rel=1e-12)
    z = np.array([0.0, 11e3, 80e3])
    np.testing.assert_allclose(thin.speed_of_sound(z), smooth.speed_of_sound(z), rtol=0, atol=0)
    np.testing.assert_allclose(thin.pressure(z), smooth.pressure(z), rtol=0, atol=0)
    exact = DensityScaledAtmosphere(ATM, 1.1)
    rho, sound = exact.density_and_speed_of_sound_scalar(20e3)
    rho0, sound0 = ATM.density_and_speed_of_sound_scalar(20e3)
    assert rho == pytest.approx(1.1 * rho0, rel=1e-15) and sound == sound0
