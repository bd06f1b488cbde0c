"""Burn – Kepler coast – burn guidance (ps_guidance.realtime.ascent_coast_guidance): one whole closed-loop
flight of ``ours-III-coast`` (simplified aerodynamics in truth and guidance) against the issue-5 targets, and
the pieces it is made of.

Yardstick: the converged open-loop long-coast optimum of the simplified-aero Table 8.1 problem, m_f/m_o =
0.0422613 at t_f 2249 s (3×20 → 3×40 LGL points agree within 4e-6; docs/rea_problems.md "Table 8.1 local
optima", recomputed by tests/problems_rea/test_ascent_coast.py)."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ps_guidance.flight import fly, report_of
from ps_guidance.flight.cases import CASES
from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE, launch_initial_state
from ps_guidance.realtime.ascent_coast_guidance import (MODE_PHASES, AscentCoastGuidanceConfig,
                                                        AscentCoastGuidanceProblem)
from ps_guidance.realtime.types import CommandStatus

LONG_COAST_OPTIMUM_SIMPLIFIED = 0.0422613
APOGEE_TOLERANCE_M = 300.0


def untimed(name: str):
    """``name`` without re-plan deadlines: every re-solve runs to IPOPT's (early-exit) convergence, so the
    flight does not depend on the machine's load (with 0.2 s deadlines the same test saw e from 6e-6 to
    1.3e-4 between runs; timing belongs to bench/bench_realtime.py)."""
    return replace(CASES[name], wall_budget_s=None)


@pytest.fixture(scope="module")
def coast_flight():
    return fly(untimed("ours-III-coast"))


def test_flight_meets_the_orbit_targets_and_the_mass_yardstick(coast_flight):
    report = report_of(coast_flight)
    target = REA_SINGLE_STAGE_GUIDANCE.target
    assert coast_flight.end_reason == "cutoff"
    assert abs(report.final_altitude_km * 1e3 - (target.radius - REA_SINGLE_STAGE_GUIDANCE.vehicle.planet.radius)) < 100.0
    assert abs(report.final_speed_km_s * 1e3 - target.speed) < 0.5
    assert report.eccentricity < 1e-4
    assert abs(report.inclination_deg - math.degrees(target.inclination)) < 1e-3
    assert report.max_q_pa <= 1.01 * 15e3
    # The issue-5 target, within 0.5 % of the converged optimum: untimed -0.36 % (0.042099, session 5), timed
    # -0.38 %. Before the session-4 fixes (exact engine switches, the drag loss of the cut-off state, the apogee
    # cut-off; docs/realtime.md) the same untimed flight ended at -3.4 %.
    assert report.final_mass_fraction >= 0.995 * LONG_COAST_OPTIMUM_SIMPLIFIED
    assert report.final_time_s > 1500.0          # the long coast (the short-coast flights end near 980 s)


def test_flight_runs_the_three_modes_in_order_and_coasts_engine_off(coast_flight):
    engine = coast_flight.engine
    # burn 2 (~3 s) is shorter than the engine's terminal phase: the last re-plans are coast plans
    assert engine.problem.mode in ("coast", "insertion")
    statuses = coast_flight.command_status
    coast = statuses == int(CommandStatus.COAST)
    assert coast.sum() * coast_flight.case.step_s > 1500.0      # the engine is off for > 1500 s
    assert np.all(coast_flight.thrust[coast] == 0.0)
    # coasting cycles are holds (no NLP), a coast re-plan every coast_replan_period_s
    held = [r for r in engine.records if not r.solved]
    assert len(held) > 1000
    assert all(r.status != CommandStatus.SOLVER_FAILED for r in engine.records)


def test_the_coast_aims_its_apogee_above_the_target_by_the_margin(coast_flight):
    """The apogee cut-off aims a margin above the target (a low apogee costs the insertion burn dearly, a high
    one little): at least ``apogee_cutoff_margin_m``, and at least ``apogee_cutoff_drag_fraction`` of the
    apogee the drag after cut-off is predicted to take (the prediction's error grows with it). The truth's
    osculating apogee in the drag-free coast lands there."""
    from ps_guidance.models import orbital_elements
    planet, target = REA_SINGLE_STAGE_GUIDANCE.vehicle.planet, REA_SINGLE_STAGE_GUIDANCE.target
    config = coast_flight.case.guidance
    margin = coast_flight.engine.problem.apogee_cutoff_margin_flown_m
    assert config.apogee_cutoff_margin_m == 1000.0 and margin >= 1000.0
    assert margin <= max(1000.0, 3000.0 * config.apogee_cutoff_drag_fraction)   # the drag takes ~2 km nominally
    coast = np.flatnonzero(coast_flight.command_status == int(CommandStatus.COAST))
    middle = coast[len(coast) // 2]                     # well above the air: ~250 km and climbing
    x = coast_flight.states[middle]
    apogee = orbital_elements(x[:3], x[3:6], planet.mu).apogee_radius
    assert apogee - target.radius == pytest.approx(margin, abs=APOGEE_TOLERANCE_M)


def test_commanded_attitude_stays_unit_and_continuous_over_the_coast():
    """Mid-coast (800 s, a coast plan after coast plans): the plan's own coast command and the switch from the
    plan before it."""
    plan, previous = fly(untimed("ours-III-coast"), stop_time=800.0).engine._active
    assert plan.snapshot.problem == "rea_ascent_coast_guidance" and plan.coasts
    coast = plan.coasts[0]
    assert coast.start == pytest.approx(plan.t_start) and coast.end > 1500.0
    t = np.linspace(coast.start, coast.end, 2001)
    quats = np.array([plan.command(x).attitude for x in t])
    assert all(plan.command(x).status == CommandStatus.COAST and plan.command(x).thrust == 0.0 for x in t[::50])
    assert np.allclose(np.linalg.norm(quats, axis=1), 1.0, atol=1e-9)
    assert np.all(np.sum(quats[1:] * quats[:-1], axis=1) > math.cos(math.radians(1.0) / 2.0))
    # the coast plan took over from the attitude the previous plan was commanding (no jump at the switch)
    q_new, q_old = plan.command(plan.t_start).attitude, previous.command(plan.t_start).attitude
    assert abs(float(np.dot(q_new, q_old))) > math.cos(math.radians(0.01) / 2.0)


def test_modes_phases_and_drag_loss():
    adapter = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig())
    assert {m: tuple(p.name for p in adapter.problems[m].phases) for m in MODE_PHASES} == MODE_PHASES
    assert adapter.problems["coast"].runtime_parameters and not adapter.problems["insertion"].static_parameters
    # drag after a ~97 km cut-off at orbital speed: a few m/s (the flight plans ~3.8); none from 300 km up
    start = launch_initial_state(REA_SINGLE_STAGE_GUIDANCE.launch_site, REA_SINGLE_STAGE_GUIDANCE.vehicle.planet)
    up = start.position / np.linalg.norm(start.position)
    east = np.cross([0.0, 0.0, 1.0], up)
    east /= np.linalg.norm(east)
    for altitude, low, high in ((97e3, 1.0, 10.0), (300e3, 0.0, 1e-9)):
        r = up * (6371e3 + altitude)
        v = 7800.0 * (math.cos(math.radians(2.0)) * east + math.sin(math.radians(2.0)) * up)
        assert low <= adapter.drag_loss(np.concatenate([r, v, [17e3]])) <= high


def test_the_q_slack_lift_is_registered_on_every_relaxed_phase_and_only_when_asked():
    """``q_slack_lift`` (session 19): the boost NLP's two atmospheric phases have the relaxed q row and lift their
    slack; burn 2 (coast and insertion NLPs) has no q row. The shipped coast guidance turns it on."""
    from ps_guidance.flight.cases import OURS_COAST_GUIDANCE
    assert OURS_COAST_GUIDANCE.q_slack_lift
    on = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig(q_slack_lift=True))
    off = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig())
    assert {mode: len(solver._slack_lifts) for mode, solver in on.solvers.items()} == {
        "boost": 2, "coast": 0, "insertion": 0}
    assert not any(solver._slack_lifts for solver in off.solvers.values())


def test_the_attitude_hessian_shift_is_on_the_boost_quaternions_only_and_only_when_asked():
    """``attitude_hessian_shift`` (session 22): the boost NLP's warm and recovery instances step with the shift on
    the four quaternion controls of each listed phase; the coast and insertion NLPs keep the exact Hessian, and
    so does everything without the setting. The shipped coast guidance leaves it off (session 22)."""
    from ps_guidance.flight.cases import ATTITUDE_HESSIAN_SHIFT, OURS_COAST_GUIDANCE
    assert OURS_COAST_GUIDANCE.attitude_hessian_shift == ()
    assert dict(ATTITUDE_HESSIAN_SHIFT) == {"near": 0.1, "burn1": 0.03, "burn2": 0.03}
    on = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig(
        attitude_hessian_shift=(("near", 0.1), ("burn1", 0.03))))
    boost = on.solvers["boost"]
    assert boost.warm_hessian_shift == {**{("near", q): 0.1 for q in ("qx", "qy", "qz", "qw")},
                                        **{("burn1", q): 0.03 for q in ("qx", "qy", "qz", "qw")}}
    assert boost._recovery is not None
    assert on.solvers["coast"].warm_hessian_shift == {} and on.solvers["insertion"].warm_hessian_shift == {}
    off = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig())
    assert not any(solver.warm_hessian_shift for solver in off.solvers.values())


def test_drag_loss_against_an_independent_integration():
    """``drag_loss`` (Heun, 4 s steps, plain floats) against DOP853 of the same model: drag opposite to the
    air-relative velocity, C_A 0.6, A 61 m^2, stopped where the arc climbs through 250 km. Below the
    drag-free orbits (80 km, 1° up) the arc falls back in and loses kilometres per second; a drag with the
    wrong sign (the session-4 code integrated one) lost 49 m/s there."""
    from scipy.integrate import solve_ivp

    from ps_guidance.models.atmosphere import UsStandardAtmosphere1976

    mission = REA_SINGLE_STAGE_GUIDANCE
    planet, atmosphere = mission.vehicle.planet, UsStandardAtmosphere1976()
    adapter = AscentCoastGuidanceProblem(mission, AscentCoastGuidanceConfig())
    start = launch_initial_state(mission.launch_site, planet)
    up = start.position / np.linalg.norm(start.position)
    east = np.cross([0.0, 0.0, 1.0], up)
    east /= np.linalg.norm(east)

    def reference(x):
        def rate(t, y):
            r, v = y[:3], y[3:6]
            radius = np.linalg.norm(r)
            air = v - np.cross([0.0, 0.0, planet.rotation_rate], r)
            speed = np.linalg.norm(air)
            drag = -0.5 * atmosphere.density(max(radius - planet.radius, 0.0)) * speed * 61.0 * 0.6 / x[6] * air
            return np.concatenate([v, -planet.mu * r / radius ** 3 + drag, [np.linalg.norm(drag)]])

        def climbs_out(t, y):
            return np.linalg.norm(y[:3]) - planet.radius - 250e3
        climbs_out.terminal, climbs_out.direction = True, 1
        return solve_ivp(rate, (0.0, 1500.0), np.concatenate([x[:6], [0.0]]), method="DOP853", rtol=1e-10,
                         atol=1e-8, events=climbs_out).y[6, -1]

    for altitude, gamma_deg in ((97e3, 2.0), (80e3, 1.0)):
        r = up * (planet.radius + altitude)
        v = 7800.0 * (math.cos(math.radians(gamma_deg)) * east + math.sin(math.radians(gamma_deg)) * up)
        x = np.concatenate([r, v, [17e3]])
        assert adapter.drag_loss(x) == pytest.approx(reference(x), rel=1e-2)
    assert adapter.drag_loss(x) > 1e3


def test_the_thrust_direction_attitude_replaces_the_quaternion_in_every_nlp():
    """``attitude="thrust-direction"`` (session 23): every phase of the three NLPs carries (T, ux, uy, uz) and the
    row |u|² = 1 instead of the quaternion, its unit row and the roll row; the lift-off controls point body +X
    where the App. D attitude does; the commands built from a plan are unit quaternions, sign-continuous, whose
    body +X is the plan's u and whose body +Z lies in the launch plane. An unknown attitude is refused."""
    from ps_guidance.models.attitude import rotation_matrix
    from ps_guidance.problems.rea.ascent_model import orbit_plane_axes
    adapter = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig(attitude="thrust-direction"))
    assert adapter.control_names == ("T", "ux", "uy", "uz")
    for mode, solver in adapter.solvers.items():
        for name, layout in solver.transcribed.layouts.items():
            assert tuple(c for c in layout.control_names if c != "q_slack") == ("T", "ux", "uy", "uz"), (mode, name)
            assert "unit thrust direction |u|^2 = 1" in layout.path_names
            assert not any("quaternion" in row or "roll" in row for row in layout.path_names), (mode, name)
    liftoff = adapter.liftoff_controls()
    x_axis = rotation_matrix(launch_initial_state(REA_SINGLE_STAGE_GUIDANCE.launch_site,
                                                  REA_SINGLE_STAGE_GUIDANCE.vehicle.planet).quaternion)[:, 0]
    np.testing.assert_allclose([liftoff[c] for c in ("ux", "uy", "uz")], x_axis, atol=1e-15)

    class _Phase:       # what node_commands reads of a plan's phase
        def __init__(self, t, u):
            self.time, self.controls = t, {"T": np.full(t.size, 1e6), "ux": u[:, 0], "uy": u[:, 1], "uz": u[:, 2]}

    turn = np.radians(np.linspace(0.0, 80.0, 9))
    up, east = x_axis, np.cross(orbit_plane_axes(REA_SINGLE_STAGE_GUIDANCE)[2], x_axis)
    u = np.cos(turn)[:, None] * up + np.sin(turn)[:, None] * east
    plan = type("Plan", (), {"phases": (_Phase(np.arange(5.0), u[:5]), _Phase(np.arange(5.0, 9.0), u[5:])),
                             "runtime_parameters": {}})()
    times, thrust, quats = adapter.node_commands(plan)
    r = rotation_matrix(quats)
    np.testing.assert_allclose(r[:, :, 0], u, atol=1e-14)
    np.testing.assert_allclose(r[:, :, 2] @ orbit_plane_axes(REA_SINGLE_STAGE_GUIDANCE)[2], 0.0, atol=1e-14)
    assert np.all(np.einsum("ij,ij->i", quats[1:], quats[:-1]) > 0.0) and times.size == 9
    with pytest.raises(ValueError, match="attitude must be one of"):
        AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, AscentCoastGuidanceConfig(attitude="euler"))
