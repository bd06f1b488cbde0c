"""Online thrust-scale estimation from measured states (ThrustScaleEstimator, engine wiring)."""
from __future__ import annotations

import numpy as np
import pytest

from ps_guidance.realtime.estimation import ThrustScaleEstimator


def test_estimator_recovers_the_delivered_thrust_scale_from_noisy_velocity_residuals():
    """Synthetic pairs: the model flies ŝ·T, the vehicle 0.982·T; residual = (s − ŝ)·Δv_T + noise
    (0.03 m/s: two navigation velocities of 0.02 m/s). The estimate converges and is fed back as ŝ."""
    rng = np.random.default_rng(4)
    estimator, model_scale, true_scale = ThrustScaleEstimator(), 1.0, 0.982
    for k in range(25):
        direction = np.array([np.cos(0.02 * k), np.sin(0.02 * k), 0.1])
        thrust_dv = 30.0 * direction / np.linalg.norm(direction)     # ~3 g over 1 s
        residual = (true_scale - model_scale) * thrust_dv + rng.normal(0.0, 0.03, 3)
        model_scale = estimator.update(residual, thrust_dv, model_scale)
    assert model_scale == pytest.approx(true_scale, abs=1e-3)
    assert estimator.samples == 25


def test_estimator_ignores_coast_samples_and_stays_within_its_bounds():
    estimator = ThrustScaleEstimator()
    # a coast: no thrust increment, a residual from something else (nothing to learn about thrust)
    assert estimator.update(np.array([0.5, 0.0, 0.0]), np.zeros(3), 1.0) == 1.0
    assert estimator.samples == 0
    # an absurd sample (navigation glitch) is clipped to the plausibility bounds
    assert estimator.update(np.array([-100.0, 0.0, 0.0]), np.array([20.0, 0.0, 0.0]), 1.0) == estimator.bounds[0]


def test_engine_learns_a_thrust_deficit_in_flight_from_navigation_states_only():
    """ours-IV with 2 % less thrust than commanded (truth only: the engine never sees the dispersion), to
    330 s: above ~80 km the estimate from measured state pairs converges to the delivered scale and
    is what the engine's predictions use (4 s cycle: pairs up to the estimator's 5 s apart are used)."""
    from dataclasses import replace

    from ps_guidance.flight import fly
    from ps_guidance.flight.cases import CASES
    from ps_guidance.models import Dispersions

    case = replace(CASES["ours-IV"], cycle_s=4.0, wall_budget_s=None, step_s=0.1,
                   dispersions=Dispersions(thrust_scale=0.98))
    result = fly(case, stop_time=330.0)
    engine = result.engine
    assert engine.thrust_estimator.samples >= 3
    assert engine.problem.thrust_model_scale == pytest.approx(0.98, abs=2e-3)


def _vacuum_node(mission):
    """State and controls of a node at 300 km (no air: the rates are thrust and gravity only), thrust 0.9 T_max
    along the velocity's direction."""
    from types import SimpleNamespace

    from ps_guidance.models import EARTH_REA, launch_initial_state
    start = launch_initial_state(mission.launch_site, EARTH_REA)
    up = start.position / np.linalg.norm(start.position)
    r, v = up * (EARTH_REA.radius + 300e3), start.velocity + 7000.0 * np.cross([0.0, 0.0, 1.0], up)
    x = SimpleNamespace(**dict(zip(("rx", "ry", "rz", "vx", "vy", "vz"), map(float, np.concatenate([r, v])))), m=6e4)
    u = SimpleNamespace(T=0.9 * mission.vehicle.max_thrust, qx=0.0, qy=0.0, qz=0.0, qw=1.0, q_slack=0.0)
    return x, u


@pytest.mark.parametrize("mode", ["boost", "coast", "insertion"])
def test_the_burn_coast_burn_nlps_fly_the_thrust_estimate_in_dynamics_mass_flow_and_the_4g_row(mode):
    """THRUST_SCALE s in every NLP of the coast guidance: at a vacuum node the thrust's share of the velocity
    rate, the mass flow and the sensed acceleration are s times those of the nominal thrust, while the control
    T (the command) keeps its T_max bound; without ``plan_thrust_scale`` no such parameter exists."""
    from ps_guidance.realtime.ascent_coast_guidance import AscentCoastGuidanceConfig, build_guidance_problem
    from ps_guidance.realtime.ascent_guidance import AIR_DENSITY, AXIAL_CORRECTION, NEAR_Q_FACTOR, THRUST_SCALE
    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE
    mission = REA_SINGLE_STAGE_GUIDANCE
    problem = build_guidance_problem(mission, AscentCoastGuidanceConfig(), mode)
    assert THRUST_SCALE in [p.name for p in problem.runtime_parameters]
    phase = problem.phases[-1]                                             # burn 2 (vacuum) in every mode
    assert phase.control("T").upper == mission.vehicle.max_thrust
    x, u = _vacuum_node(mission)
    rows = {c.name: c for c in phase.path_constraints}
    sensed = rows["max sensed acceleration |a|^2 <= (4 g0)^2"].function

    def evaluate(scale):
        p = {THRUST_SCALE: scale, AIR_DENSITY: 1.0, NEAR_Q_FACTOR: 1.0, **{name: 0.0 for name in AXIAL_CORRECTION}}
        rates = phase.dynamics_function(0.0, x, u, p)
        return np.array([float(rates[n]) for n in ("vx", "vy", "vz")]), float(rates["m"]), float(sensed(0.0, x, u, p))

    (a1, mdot1, s1), (a2, mdot2, s2) = evaluate(1.0), evaluate(1.02)
    thrust_share = u.T / x.m                                               # along body +X (identity attitude)
    assert np.linalg.norm(a2 - a1) == pytest.approx(0.02 * thrust_share, rel=1e-9)
    assert mdot2 / mdot1 == pytest.approx(1.02, rel=1e-12)
    assert s2 / s1 == pytest.approx(1.02 ** 2, rel=1e-9)
    plain = build_guidance_problem(mission, AscentCoastGuidanceConfig(plan_thrust_scale=False), mode)
    assert THRUST_SCALE not in [p.name for p in plain.runtime_parameters]


def test_the_coast_guidance_slews_its_nlps_thrust_parameter_to_the_engines_estimate():
    """A cold start plans with the estimate itself; after it, the NLPs' THRUST_SCALE follows a new estimate
    at ``thrust_scale_rate_per_s`` (0.1 %/s) and then stays on it; every mode's solver gets the planned value.
    Why the slew: the whole 1.6 % error landing in one re-solve made the first 16 timed cycles of dispersed
    seed 0 miss their deadlines (session 17: 22 misses against 3 with the nominal thrust planned)."""
    from dataclasses import replace

    from ps_guidance.realtime.ascent_coast_guidance import AscentCoastGuidanceConfig, AscentCoastGuidanceProblem
    from ps_guidance.realtime.ascent_guidance import THRUST_SCALE
    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE
    config = AscentCoastGuidanceConfig()
    assert config.thrust_scale_rate_per_s == 0.001
    adapter = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, config)
    adapter.thrust_model_scale = 1.0137
    assert adapter.update_planned_thrust_scale(0.0, first=True) == 1.0137          # cold: no plan to stay near
    adapter.thrust_model_scale = 0.982
    planned = [adapter.update_planned_thrust_scale(t) for t in (1.0, 2.0, 2.0, 4.5, 40.0, 41.0)]
    assert planned == pytest.approx([1.0127, 1.0117, 1.0117, 1.0092, 0.982, 0.982], abs=1e-12)
    for solver in adapter.solvers.values():
        adapter.apply_estimates(solver)
        assert solver.parameter_values[solver.transcribed.runtime_index[THRUST_SCALE]] == adapter.planned_thrust_scale
    immediate = AscentCoastGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, replace(config, thrust_scale_rate_per_s=None))
    immediate.update_planned_thrust_scale(0.0, first=True)
    immediate.thrust_model_scale = 0.982
    assert immediate.update_planned_thrust_scale(1.0) == 0.982


def test_with_the_axial_estimate_its_joint_thrust_scale_is_the_engines_thrust_estimate():
    """Dispersed seed 1 (thrust +1.79 %) flown to 60 s: the q < 5 Pa estimator takes no sample in the air, the
    joint fit does, and its scale is what the predictions and the NLPs fly (session 14: at 60 s the q-gated
    estimate of seed 12 was still 1, the joint one within 1e-4 of the truth)."""
    from dataclasses import replace

    from ps_guidance.flight import case_named, fly
    case = case_named("ours-IV-coast-dispersed", 1)
    result = fly(replace(case, wall_budget_s=None), stop_time=60.0)
    engine = result.engine
    assert engine.thrust_estimator.samples == 0
    assert engine.problem.thrust_model_scale == engine.axial_estimator.thrust_scale
    assert engine.problem.thrust_model_scale == pytest.approx(case.dispersions.thrust_scale, abs=1e-3)
    # the NLPs' slewed value has caught up (1.8 % at 0.1 %/s: 18 s) with the estimate of the cycle before: the
    # coast engine samples after publishing its plan (axial_estimate_after_publish; measured 4e-8 apart at 60 s)
    assert engine.problem.planned_thrust_scale == pytest.approx(engine.problem.thrust_model_scale, abs=1e-5)
