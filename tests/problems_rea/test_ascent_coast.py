"""Burn–coast–burn formulation of the Table 8.1 problem (rea_ascent_single_stage_coast) at its default mesh.

What is asserted is what the formulation and the physics require, not one machine's digits: the Kepler coast
is exact; the solve converges into the long-coast basin with a positive coast; the phases are linked and keep
their roles (burns burn, the glide coasts, the coast stays above the atmosphere); the orbit is met; the mass
beats both Rea's single-phase optimum and the same formulation held at the short-coast t_f; the finite
insertion burn cannot beat the impulsive (patched-conic) one and comes close to it; the drag the Kepler
coast neglects is small."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ps_guidance.models import STANDARD_GRAVITY, orbital_elements
from ps_guidance.problems.rea import REA_BY_NAME, ascent_single_stage_coast as bcb, solve_entry
from ps_guidance.problems.rea._ascent3d import STATES

MU = bcb.MISSION.vehicle.planet.mu


def _vectors(values):
    return (np.array([values["rx"], values["ry"], values["rz"]]), np.array([values["vx"], values["vy"], values["vz"]]))


@pytest.fixture(scope="module")
def runs():
    """The registry path (what `ps-guidance solve rea_ascent_single_stage_coast` runs): Rea's single-phase
    20-node bootstrap (the short-coast optimum), then the burn–coast–burn solve seeded by it; and the same
    formulation held at the short-coast t_f."""
    result = solve_entry(REA_BY_NAME["rea_ascent_single_stage_coast"])
    single, coast = result.seed, result.solution
    short, _ = bcb.solve_on_mesh(single, bcb.DEFAULT_POINTS, final_time_s=single.phase().tf)
    return single, coast, short


@pytest.mark.parametrize("delta_e", [0.0, 0.4, 2.6, 3.6])
def test_kepler_arc_is_exact(delta_e):
    """f and g functions against a tight numerical integration of the two-body problem, and the inverse
    (ΔE from the time of flight)."""
    r0, v0 = np.array([6.49e6, 2.0e5, 3.4e6]), np.array([-3.0e3, 6.4e3, 1.9e3])
    r, v, dt = bcb.kepler_arc(r0, v0, delta_e, MU)
    if delta_e == 0.0:
        assert dt == 0.0 and np.allclose(r, r0) and np.allclose(v, v0)
        return
    flown = solve_ivp(lambda t, y: np.concatenate([y[3:], -MU * y[:3] / np.linalg.norm(y[:3]) ** 3]), (0.0, dt),
                      np.concatenate([r0, v0]), method="DOP853", rtol=1e-12, atol=1e-6)
    assert np.max(np.abs(flown.y[:3, -1] - r)) < 1e-3            # m
    assert np.max(np.abs(flown.y[3:, -1] - v)) < 1e-6            # m/s
    assert bcb.eccentric_anomaly_change(r0, v0, dt, MU) == pytest.approx(delta_e, abs=1e-10)


def test_long_coast_basin_with_orbit_met(runs):
    single, coast, _ = runs
    assert single.success and len(single.phases) == 1
    assert coast.success and [p.name for p in coast.phases] == list(bcb.PHASES)
    d = bcb.phase_summary(coast)
    assert d["coast_s"] > 1000.0                                   # a long coast, engine off
    assert d["coast_delta_e_rad"] > 1.0 and d["kepler_coast_s"] > 0.0
    assert 90.0 < d["coast_sweep_deg"] < 200.0                     # about half an orbit, not more
    el = orbital_elements(*_vectors(coast.phase("burn2").final()), MU)
    target = bcb.MISSION.target
    assert el.radius == pytest.approx(target.radius, abs=1.0)
    assert el.speed == pytest.approx(target.speed, abs=1e-3)
    assert abs(el.flight_path_angle) < 1e-7
    assert math.degrees(el.inclination) == pytest.approx(28.0, abs=1e-5)


def test_phases_linked_by_the_kepler_arc(runs):
    _, coast, _ = runs
    b1, glide, b2 = (coast.phase(n) for n in bcb.PHASES)
    assert b1.tf == pytest.approx(glide.t0, abs=1e-6)
    assert glide.tf - glide.t0 == pytest.approx(bcb.GLIDE_S, abs=1e-6)
    for name in STATES:
        assert b1.states[name][-1] == pytest.approx(glide.states[name][0], rel=1e-9, abs=1e-6)
    assert glide.states["m"][-1] == pytest.approx(b2.states["m"][0], rel=1e-9)
    r, v, dt = bcb.kepler_arc(*_vectors(glide.final()), float(coast.static_parameters[bcb.COAST_PARAMETER]), MU)
    r2, v2 = _vectors(b2.initial())
    assert np.max(np.abs(np.array(r) - r2)) < 1e-2 and np.max(np.abs(np.array(v) - v2)) < 1e-5
    assert b2.t0 - glide.tf == pytest.approx(dt, abs=1e-6)


def test_phase_roles(runs):
    """Burns burn (T/m ≥ the floor), the glide only trickles, the Kepler coast stays above the atmosphere,
    the insertion burn is short and at the top of the transfer orbit."""
    _, coast, _ = runs
    b1, glide, b2 = (coast.phase(n) for n in bcb.PHASES)
    floor = bcb.MIN_THRUST_ACCELERATION_G * STANDARD_GRAVITY
    for burn in (b1, b2):
        assert np.all(burn.controls["T"] / burn.states["m"] >= floor * (1.0 - 1e-6))
    assert np.all(glide.controls["T"] <= bcb.GLIDE_MAX_THRUST_ACCELERATION_G * STANDARD_GRAVITY
                  * glide.states["m"] * (1.0 + 1e-6) + 1e-6)
    d = bcb.phase_summary(coast)
    assert d["min_coast_altitude_km"] >= bcb.COAST_MIN_ALTITUDE / 1e3 - 1e-3
    assert d["glide_propellant_kg"] < 5.0
    assert d["burn2_s"] < 0.05 * d["coast_s"]
    assert d["coast_apogee_km"] == pytest.approx(400.0, abs=5.0)


def test_beats_the_short_coast_optimum(runs):
    """The long coast is better than Rea's single-phase optimum at the same N and than the same formulation
    held at that optimum's (short-coast) t_f."""
    single, coast, short = runs
    assert short.success
    assert short.phase("burn2").tf == pytest.approx(single.phase().tf, abs=1e-6)
    assert coast.objective > single.objective
    assert coast.objective > short.objective
    assert coast.phase("burn2").tf > short.phase("burn2").tf


def test_patched_conic_bound(runs):
    """A finite insertion burn costs at least the impulsive apogee burn from the same coast orbit, and a
    burn of a few seconds costs little more."""
    _, coast, _ = runs
    d = bcb.phase_summary(coast)
    assert coast.objective <= d["impulsive_mass_fraction"] * (1.0 + 1e-7)
    assert coast.objective == pytest.approx(d["impulsive_mass_fraction"], rel=1e-3)


def test_coast_drag_is_negligible(runs):
    _, coast, _ = runs
    check = bcb.coast_drag_check(coast)
    assert check["drag_delta_v_m_s"] < 0.5
    assert check["max_dynamic_pressure_pa"] < 5.0
