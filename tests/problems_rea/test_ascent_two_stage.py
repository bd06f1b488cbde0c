"""Rea Ch. 7 two-stage 3-D ascent (Tables 7.1–7.7): with Table 7.2 as printed the vehicle cannot reach the
400 km / 28° orbit. Asserted numerically (docs/rea_problems.md, "Two-stage 3-D ascent"), not xfailed."""
import math

import pytest

from ps_guidance.models import STANDARD_GRAVITY
from ps_guidance.problems.rea import ascent_two_stage as two
from ps_guidance.problems.rea.guess import cold_start

VEHICLE = two.MISSION.vehicle


def ideal_delta_v() -> float:
    """Σ V_exit ln(m_ignition / m_burnout) over the stages, all propellant burnt (rocket equation)."""
    dv = 0.0
    for index, stage in enumerate(VEHICLE.stages):
        m_ign = VEHICLE.stage_initial_mass(index)
        dv += VEHICLE.exhaust_velocity * math.log(m_ign / (m_ign - stage.propellant_mass))
    return dv


def test_table_7_2_as_printed():
    """Table 7.2/7.4 read as printed: stage masses 248 950 / 134 040 kg (sum = Table 8.1's 382 990 kg),
    propellant fractions 0.8324 / 0.88217, Isp 300 s for both stages."""
    s1, s2 = VEHICLE.stages
    assert (s1.initial_mass, s2.initial_mass) == (248950.0, 134040.0)
    assert s1.propellant_mass == pytest.approx(0.8324 * 248950.0)
    assert s2.propellant_mass == pytest.approx(0.88217 * 134040.0)
    assert VEHICLE.exhaust_velocity == pytest.approx(300.0 * STANDARD_GRAVITY)


def test_ideal_delta_v_budget():
    """Ideal Δv = 2942.0 [ln(382990/175764.0) + ln(134040/15793.9)] = 2291 + 6292 = 8583 m/s, against
    V_circ(400 km) = 7672.6 m/s minus the 409 m/s launch-site rotation plus the ~0.47 km/s the climb to
    400 km costs impulsively (Hohmann from the surface: 7738 m/s); the remaining 845 m/s must cover gravity,
    drag and steering losses at lift-off T/W = 1.2."""
    dv = ideal_delta_v()
    assert dv == pytest.approx(8583.0, abs=1.0)
    mu, r0, rf = VEHICLE.planet.mu, VEHICLE.planet.radius, two.MISSION.target.radius
    a = 0.5 * (r0 + rf)
    v_perigee = math.sqrt(mu * (2.0 / r0 - 1.0 / a))
    hohmann = (v_perigee - 409.08) + (math.sqrt(mu / rf) - v_perigee * r0 / rf)
    assert hohmann == pytest.approx(7738.0, abs=5.0)
    assert dv - hohmann == pytest.approx(845.0, abs=10.0)


def test_phantom_propellant_shows_the_shortfall():
    """Relaxation that can only help the vehicle: q and |a| limits removed, t_f ≤ 3000 s, and the stage-2
    dry-mass floor lowered to 1 t ("phantom propellant"). The optimum still burns below the dry mass:
    the vehicle lacks ≥ 0.5 km/s of Δv (measured: m_f ≈ 12.0 t at 10/10 nodes, 806 m/s; 12.4 t with the
    limits at 20/30, 720 m/s — docs)."""
    start = cold_start(two, {"stage1": 10, "stage2": 10}, second_order=False,
                       setup_kwargs={"final_mass_floor": 1000.0, "path_limits": False, "tf_max": 3000.0})
    solution = start.solution
    assert solution.success
    m_f = float(solution.phases[-1].states["m"][-1])
    dry = VEHICLE.stages[-1].dry_mass
    shortfall = VEHICLE.exhaust_velocity * math.log(dry / m_f)
    assert m_f < dry
    assert shortfall > 500.0
    assert ideal_delta_v() + shortfall > 9000.0      # Δv the mission needs in this model, > 8583 available


def test_closure_reading_reaches_the_orbit():
    """The closure reading (both engines at Isp 331 s, ascent_two_stage_k1) is feasible: the optimum keeps
    propellant margin above the stage-2 dry mass, burns stage 1 to its dry mass before staging, and the plan
    flown on the truth model between the nodes ends near the target orbit."""
    from ps_guidance.problems.rea import ascent_two_stage_k1 as k1
    from ps_guidance.problems.rea.checks import between_node_check

    k1_vehicle = k1.MISSION.vehicle
    assert k1_vehicle.exhaust_velocity == pytest.approx(331.0 * STANDARD_GRAVITY)
    assert k1_vehicle.max_thrust == pytest.approx(VEHICLE.max_thrust)        # T/W 1.2 on m_o, unchanged
    start = cold_start(k1, {"stage1": 10, "stage2": 10})
    solution = start.solution
    assert solution.success
    stage1, stage2 = solution.phases
    m_f = float(stage2.states["m"][-1])
    assert m_f > VEHICLE.stages[-1].dry_mass + 100.0                          # measured 15 998 kg vs 15 794 kg
    burnout = VEHICLE.stage_mass_bounds(0)[0]
    assert float(stage1.states["m"][-1]) == pytest.approx(burnout, rel=1e-4)  # stage 1 burnt out at staging
    full_thrust_burn = VEHICLE.stages[0].propellant_mass * k1_vehicle.exhaust_velocity / VEHICLE.max_thrust
    assert full_thrust_burn <= stage1.tf < full_thrust_burn + 20.0            # throttled at q: 149.2 s vs 150.5 s
    check = between_node_check(solution)
    assert abs(check.terminal_errors["inclination_deg"]) < 0.2
    assert abs(check.terminal_errors["speed_m_s"]) < 200.0
