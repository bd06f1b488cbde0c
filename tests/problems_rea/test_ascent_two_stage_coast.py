"""Two-stage ascent, closure reading, stage 2 burn–coast–burn (rea_ascent_two_stage_k1_coast) at its default mesh.

What is asserted is what the formulation and the physics require, not one machine's digits: the registry path
converges into a long-coast optimum; stage 1 burns out at staging (not before its full-thrust burn time) and
stage 2 starts at its stacked mass; the phases keep their roles and the Kepler arc links them; the orbit is
met; the mass beats the single-phase optimum held to t_f ≤ 1200 s at comparable N; the finite insertion burn
cannot beat the impulsive (patched-conic) one and comes close to it; the drag the Kepler coast neglects is
small."""
import math

import numpy as np
import pytest

from ps_guidance.models import STANDARD_GRAVITY, orbital_elements
from ps_guidance.problems.rea import REA_BY_NAME, ascent_two_stage_coast as tsc, ascent_two_stage_k1, solve_entry
from ps_guidance.problems.rea._ascent3d import STATES
from ps_guidance.problems.rea.guess import cold_start

VEHICLE = tsc.MISSION.vehicle
MU = VEHICLE.planet.mu


def _vectors(values):
    return (np.array([values["rx"], values["ry"], values["rz"]]), np.array([values["vx"], values["vy"], values["vz"]]))


@pytest.fixture(scope="module")
def runs():
    """The registry path (what `ps-guidance solve rea_ascent_two_stage_k1_coast` runs): the free-t_f
    single-phase closure reading on 20/30 points seeds the stage 1 + burn–coast–burn solve; and the shipped
    single-phase entry (t_f ≤ 1200 s) on the same 20/30 points, for comparison."""
    result = solve_entry(REA_BY_NAME["rea_ascent_two_stage_k1_coast"])
    bounded = cold_start(ascent_two_stage_k1, dict(tsc.SEED_POINTS)).solution
    return result.seed, result.solution, bounded


def test_long_coast_with_orbit_met(runs):
    seed, coast, _ = runs
    assert seed.success and [p.name for p in seed.phases] == ["stage1", "stage2"]
    assert coast.success and [p.name for p in coast.phases] == list(tsc.PHASES)
    d = tsc.phase_summary(coast)
    assert d["coast_s"] > 1000.0                                   # a long coast, engine off
    assert d["coast_delta_e_rad"] > 1.0 and d["kepler_coast_s"] > 0.0
    assert 90.0 < d["coast_sweep_deg"] < 200.0                     # toward the transfer apogee, not past it
    assert d["coast_apogee_km"] == pytest.approx(400.0, abs=5.0)
    assert d["burn2_s"] < 0.05 * d["coast_s"]
    el = orbital_elements(*_vectors(coast.phase("burn2").final()), MU)
    target = tsc.MISSION.target
    assert el.radius == pytest.approx(target.radius, abs=1.0)
    assert el.speed == pytest.approx(target.speed, abs=1e-3)
    assert abs(el.flight_path_angle) < 1e-7
    assert math.degrees(el.inclination) == pytest.approx(28.0, abs=1e-5)
    assert d["dry_mass_margin_kg"] > 0.0


def test_staging(runs):
    """Stage 1 is burnt out when it is dropped, which cannot be earlier than its full-thrust burn time; R, V are
    continuous across staging and stage 2 starts at its stacked mass."""
    _, coast, _ = runs
    stage1, burn1 = coast.phase("stage1"), coast.phase("burn1")
    dry1, _ = VEHICLE.stage_mass_bounds(0)
    _, stacked2 = VEHICLE.stage_mass_bounds(1)
    propellant1 = VEHICLE.initial_mass - dry1
    full_thrust_burn_s = propellant1 / (VEHICLE.max_thrust / VEHICLE.exhaust_velocity)
    assert stage1.states["m"][-1] == pytest.approx(dry1, abs=1e-5 * propellant1)
    assert full_thrust_burn_s * (1.0 - 1e-6) <= stage1.tf < full_thrust_burn_s + 30.0
    assert burn1.t0 == pytest.approx(stage1.tf, abs=1e-6)
    assert burn1.states["m"][0] == pytest.approx(stacked2, rel=1e-12)
    for name in STATES[:6]:
        assert burn1.states[name][0] == pytest.approx(stage1.states[name][-1], rel=1e-9, abs=1e-6)


def test_phase_roles_and_kepler_link(runs):
    """Burns burn (T/m ≥ the floor), the glide only trickles, the Kepler arc joins glide and burn 2 exactly
    and stays above the atmosphere."""
    _, coast, _ = runs
    floor = tsc.MIN_THRUST_ACCELERATION_G * STANDARD_GRAVITY
    for name in ("stage1", "burn1", "burn2"):
        burn = coast.phase(name)
        assert np.all(burn.controls["T"] / burn.states["m"] >= floor * (1.0 - 1e-6))
    glide, burn2 = coast.phase("glide"), coast.phase("burn2")
    assert glide.tf - glide.t0 == pytest.approx(tsc.GLIDE_S, abs=1e-6)
    assert np.all(glide.controls["T"] <= tsc._bcb.GLIDE_MAX_THRUST_ACCELERATION_G * STANDARD_GRAVITY
                  * glide.states["m"] * (1.0 + 1e-6) + 1e-6)
    r, v, dt = tsc._bcb.kepler_arc(*_vectors(glide.final()), float(coast.static_parameters[tsc.COAST_PARAMETER]), MU)
    r2, v2 = _vectors(burn2.initial())
    assert np.max(np.abs(np.array(r) - r2)) < 1e-2 and np.max(np.abs(np.array(v) - v2)) < 1e-5
    assert burn2.t0 - glide.tf == pytest.approx(dt, abs=1e-6)
    d = tsc.phase_summary(coast)
    assert d["min_coast_altitude_km"] >= tsc._bcb.COAST_MIN_ALTITUDE / 1e3 - 1e-3
    assert d["glide_propellant_kg"] < 5.0


def test_beats_the_bounded_single_phase_optimum(runs):
    """At comparable N the long coast beats the single-phase optimum held to t_f ≤ 1200 s, and ends later."""
    _, coast, bounded = runs
    assert bounded.success and bounded.phases[-1].tf <= ascent_two_stage_k1.TF_MAX + 1e-6
    assert coast.objective > bounded.objective
    assert coast.phase("burn2").tf > ascent_two_stage_k1.TF_MAX


def test_patched_conic_bound_and_coast_drag(runs):
    """A finite insertion burn costs at least the impulsive apogee burn from the same coast orbit (with stage
    2's exhaust velocity), a burn of a few seconds little more; the drag neglected on the Kepler arc is small."""
    _, coast, _ = runs
    d = tsc.phase_summary(coast)
    assert coast.objective <= d["impulsive_mass_fraction"] * (1.0 + 1e-7)
    assert coast.objective == pytest.approx(d["impulsive_mass_fraction"], rel=1e-3)
    check = tsc.coast_drag_check(coast)
    assert check["drag_delta_v_m_s"] < 0.5
    assert check["max_dynamic_pressure_pa"] < 5.0
