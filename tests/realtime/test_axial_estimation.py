"""The in-flight axial-force estimate: its Mach basis, the joint thrust / C_A(M) fit, the NLP flying it, and
short closed-loop flights that learn the Case IV table.

Why it exists: with the truth's table in the guidance, ours-IV-coast lost 0.5 points less mass than with the
simplified C_A = 0.6 (docs/realtime.md, session 7), and a 1 % thrust error looks like an 8 % C_A error at
15 kPa, so the fit must separate the two (docs/realtime.md, "The axial force, estimated in flight").
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ps_guidance.models import AxialCorrectedAerodynamics, MachBasis, SimplifiedAerodynamics
from ps_guidance.models.aero_table import zero_lift_axial_coefficient
from ps_guidance.realtime.ascent_guidance import AXIAL_BASIS, AXIAL_CORRECTION
from ps_guidance.realtime.estimation import AxialForceEstimator


def test_the_mach_basis_is_a_smooth_partition_of_unity_that_persists_past_its_last_knot():
    basis = MachBasis()
    mach = np.array([0.0, 0.2, 0.9, 1.1, 3.0, 8.0, 12.0, 40.0, 1e4])
    phi = np.array(basis.values(mach))
    assert np.all(np.isfinite(phi)) and np.allclose(phi.sum(axis=0), 1.0, atol=1e-12)
    c = np.arange(basis.size, dtype=float)
    beyond = basis.evaluate(c.tolist(), np.array([12.0, 40.0, 1e4]))
    # flat beyond the clamp, at the last coefficient to 5 % of one knot's step (no fall-back to 0)
    assert np.ptp(beyond) < 1e-12 and abs(beyond[0] - c[-1]) < 0.05
    # the table's C_A0(M) - 0.6 is represented to 0.03 everywhere on the flown range (least squares)
    grid = np.linspace(0.1, 9.0, 400)
    design = np.array(basis.values(grid)).T
    target = zero_lift_axial_coefficient(grid) - 0.6
    fit = np.linalg.lstsq(design, target, rcond=None)[0]
    assert np.max(np.abs(design @ fit - target)) < 0.03
    # the CasADi expression is the numpy function
    m = ca.SX.sym("M")
    f = ca.Function("dca", [m], [basis.evaluate(fit.tolist(), m)])
    assert np.allclose([float(f(v)) for v in (0.5, 1.1, 2.7, 7.0, 30.0)],
                       basis.evaluate(fit.tolist(), np.array([0.5, 1.1, 2.7, 7.0, 30.0])), atol=1e-12)


def test_the_corrected_model_changes_the_axial_coefficient_only():
    base = SimplifiedAerodynamics()
    corrections = [0.1] * AXIAL_BASIS.size
    corrected = AxialCorrectedAerodynamics(base, corrections, AXIAL_BASIS)
    v = (300.0, 5.0, -8.0)
    a, b = base.body_coefficients(*v, 1.2), corrected.body_coefficients(*v, 1.2)
    assert b[0] == pytest.approx(a[0] - 0.1, abs=1e-12) and b[1:] == pytest.approx(a[1:], abs=1e-15)
    with pytest.raises(ValueError, match="corrections"):
        AxialCorrectedAerodynamics(base, [0.0, 0.0], AXIAL_BASIS)


def _synthetic_ascent(thrust_scale: float, seed: int, noise: float = 0.02):
    """Per-second samples of a 150-s climb: T/m from 13 to 40 m/s², q rising to 15 kPa and falling, Mach 0.1 → 5,
    with truth C_A = the table's C_A0(M) and delivered thrust ``thrust_scale`` x nominal; residuals of a model
    flying C_A = 0.6 and nominal thrust, as the engine forms them (body X constant, no wind)."""
    rng = np.random.default_rng(seed)
    basis = MachBasis()
    body_x = np.array([0.3, 0.2, 0.93]) / np.linalg.norm([0.3, 0.2, 0.93])
    samples = []
    for t in np.arange(1.0, 150.0):
        thrust_acc = 13.0 + 27.0 * t / 150.0
        q = 15e3 * np.sin(np.pi * t / 150.0) ** 2 * (0.2 + 0.8 * np.exp(-((t - 60.0) / 40.0) ** 2))
        mach = 0.1 + 4.9 * (t / 150.0) ** 1.5
        qa_per_m = q * 61.0 / (3.6e5 - 1.1e3 * t)
        thrust_dv = thrust_acc * body_x
        axial_dv = -qa_per_m * np.outer(body_x, basis.values(mach))
        model_axial_dv = -qa_per_m * 0.6 * body_x
        truth_delta = float(zero_lift_axial_coefficient(mach)) - 0.6
        residual = (thrust_scale - 1.0) * thrust_dv - qa_per_m * truth_delta * body_x
        residual = residual + rng.normal(0.0, noise, 3) - rng.normal(0.0, noise, 3)
        samples.append((mach, residual, thrust_dv, axial_dv, model_axial_dv))
    return basis, samples


@pytest.mark.parametrize("thrust_scale", [1.0, 1.02, 0.98])
def test_the_joint_fit_separates_a_thrust_error_from_the_axial_force(thrust_scale):
    """A ±2 % thrust error (the dispersions' bound) is learnt as thrust, not as C_A: the fit is joint."""
    basis, samples = _synthetic_ascent(thrust_scale, seed=3)
    estimator = AxialForceEstimator(basis)
    corrections = np.zeros(basis.size)
    for mach, residual, thrust_dv, axial_dv, model_axial_dv in samples:
        # the model's residual with the estimate it flies: r - dv_T (s_used - 1) - G c_used (linear here)
        r = residual - axial_dv @ corrections
        corrections = estimator.update(r, thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, corrections, mach)
    assert estimator.samples == len(samples)
    assert estimator.thrust_scale == pytest.approx(thrust_scale, abs=2e-3)
    # to 0.03 where q is high; to 0.06 through the sharp transonic rise and the low-q subsonic seconds (the
    # random-walk prior smooths a rise of 0.2 per knot)
    for mach, tolerance in ((0.5, 0.06), (1.1, 0.06), (1.3, 0.03), (1.6, 0.03), (2.0, 0.03), (3.0, 0.03)):
        truth = float(zero_lift_axial_coefficient(mach)) - 0.6
        assert estimator.axial_correction(mach) == pytest.approx(truth, abs=tolerance), mach


def test_a_fit_that_ignored_the_thrust_would_be_wrong():
    """The same samples with the thrust pinned (prior σ 1e-6) put a 2 % thrust error into C_A: what the joint
    fit is for (this is the failure the previous test guards against)."""
    basis, samples = _synthetic_ascent(1.02, seed=3)
    estimator = AxialForceEstimator(basis, thrust_sigma=1e-6)
    corrections = np.zeros(basis.size)
    for mach, residual, thrust_dv, axial_dv, model_axial_dv in samples:
        corrections = estimator.update(residual - axial_dv @ corrections, thrust_dv, axial_dv, model_axial_dv,
                                       1.0, 1.0, corrections, mach)
    errors = [abs(estimator.axial_correction(m) - (float(zero_lift_axial_coefficient(m)) - 0.6)) for m in (0.5, 1.1, 2.0)]
    assert max(errors) > 0.1


def test_thin_air_samples_fix_the_thrust_without_counting_their_mach_as_flown():
    """Samples in thin air (``flown=False``: q below ``flown_min_q_pa``) carry the thrust scale and nothing
    else: a 1.3 % thrust error is learnt from them alone; the Mach frontier stays unset and the guidance keeps
    flying its prior everywhere; the first sample in the air then moves the frontier as before."""
    basis = MachBasis()
    prior = np.linspace(-0.3, 0.1, basis.size)
    estimator = AxialForceEstimator(basis, prior_corrections=prior)
    body_x = np.array([0.0, 0.0, 1.0])
    rng = np.random.default_rng(7)
    for k in range(20):
        thrust_dv = (13.0 + 0.2 * k) * body_x
        qa_per_m = 1e-4                                  # q ~ 1 Pa: no axial force to speak of
        axial_dv = -qa_per_m * np.outer(body_x, basis.values(25.0))
        model_axial_dv = -qa_per_m * 0.6 * body_x
        residual = -0.013 * thrust_dv + rng.normal(0.0, 0.02, 3) - rng.normal(0.0, 0.02, 3)
        planned = estimator.update(residual, thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, prior, 25.0, flown=False)
        assert np.allclose(planned, prior)
    assert estimator.frontier_mach is None and estimator.samples == 20
    assert estimator.thrust_scale == pytest.approx(0.987, abs=1e-3)
    _, samples = _synthetic_ascent(0.987, seed=2, noise=0.0)
    mach, residual, thrust_dv, axial_dv, model_axial_dv = samples[30]
    estimator.update(residual, thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, prior, mach)
    assert estimator.frontier_mach == mach


def test_the_wind_share_of_the_residual_is_not_taken_for_axial_force():
    """A wind that raises q by κ = 1.2 over the whole climb, known from the air data (the air estimator's wind
    factor): the estimate is the same as in still air."""
    basis, samples = _synthetic_ascent(1.0, seed=5, noise=0.0)
    estimator = AxialForceEstimator(basis)
    corrections, kappa = np.zeros(basis.size), 1.2
    for mach, _, thrust_dv, axial_dv, _ in samples:
        qa_body = -axial_dv.sum(axis=1)                      # q A X_body / m dt (the basis sums to 1)
        used = 0.6 + float(basis.evaluate(corrections.tolist(), mach))
        true = float(zero_lift_axial_coefficient(mach))
        residual = -qa_body * (kappa * true - used)          # truth κ q A C_A,true against the model's q A C_A,used
        corrections = estimator.update(residual, thrust_dv, axial_dv, -qa_body * used, kappa, 1.0, corrections, mach)
    still_air = AxialForceEstimator(basis)
    corrections = np.zeros(basis.size)
    for mach, _, thrust_dv, axial_dv, _ in samples:
        qa_body = -axial_dv.sum(axis=1)
        used = 0.6 + float(basis.evaluate(corrections.tolist(), mach))
        residual = -qa_body * (float(zero_lift_axial_coefficient(mach)) - used)
        corrections = still_air.update(residual, thrust_dv, axial_dv, -qa_body * used, 1.0, 1.0, corrections, mach)
    for mach in (0.5, 1.1, 2.0, 3.0):
        assert estimator.axial_correction(mach) == pytest.approx(still_air.axial_correction(mach), abs=0.015), mach


def test_the_adapter_flies_the_correction_in_its_nlp_parameters_and_its_predictions():
    """The boost NLP carries one runtime parameter per knot (none with ``axial_correction=False``); the adapter
    sets them from its estimate, and its prediction model's axial force moves by q A δC_A / m along body X."""
    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE
    from ps_guidance.realtime.ascent_coast_guidance import (AscentCoastGuidanceConfig, AscentCoastGuidanceProblem,
                                                            build_guidance_problem)
    mission = REA_SINGLE_STAGE_GUIDANCE
    names = [p.name for p in build_guidance_problem(mission, AscentCoastGuidanceConfig(), "boost").runtime_parameters]
    assert all(name in names for name in AXIAL_CORRECTION)
    plain = build_guidance_problem(mission, AscentCoastGuidanceConfig(axial_correction=False), "boost")
    assert not any(p.name in AXIAL_CORRECTION for p in plain.runtime_parameters)

    adapter = AscentCoastGuidanceProblem(mission)
    assert adapter.axial_correction
    x = np.array(adapter.state_vector(_climbing_measurement(adapter)))
    attitude = np.array([0.0, 0.0, 0.0, 1.0])
    before = adapter.derivative(0.0, x, 0.0, attitude)
    body_x, qa_per_m, mach, c_a = adapter.axial_force_model(x, attitude)
    assert c_a == pytest.approx(0.6) and qa_per_m > 0.1
    adapter.set_axial_correction(np.full(AXIAL_BASIS.size, 0.1))
    after = adapter.derivative(0.0, x, 0.0, attitude)
    assert adapter.axial_force_model(x, attitude)[3] == pytest.approx(0.7)
    assert after[3:6] - before[3:6] == pytest.approx(-0.1 * qa_per_m * body_x, rel=1e-9, abs=1e-12)
    solver = adapter.solver                      # the boost mode's instance
    adapter.apply_estimates(solver)
    index = solver.transcribed.runtime_index
    assert [solver.parameter_values[index[name]] for name in AXIAL_CORRECTION] == [0.1] * AXIAL_BASIS.size


def _climbing_measurement(adapter):
    from ps_guidance.models import EARTH_REA, launch_initial_state
    from ps_guidance.realtime.types import MeasuredState
    start = launch_initial_state(adapter.mission.launch_site, EARTH_REA)
    up = start.position / np.linalg.norm(start.position)
    return MeasuredState(time=40.0, position=up * (EARTH_REA.radius + 9e3), velocity=start.velocity + 350.0 * up,
                         mass=3e5)


def _drag_impulses(result, stop_s: float):
    """Over the flown ascent up to ``stop_s``: ∫ q A C_A / m dt of the truth (the table's C_A at the true Mach and
    the truth's q), of the guidance model with its final estimate (its own air, nominal Mach), and of the
    uncorrected guidance model (C_A 0.6) [m/s]."""
    from ps_guidance.models import UsStandardAtmosphere1976
    adapter, air = result.engine.problem, UsStandardAtmosphere1976()
    estimator = result.engine.axial_estimator
    planet = result.mission.vehicle.planet
    truth = model = plain = 0.0
    keep = result.times <= stop_s
    times, states, q_truth = result.times[keep], result.states[keep], result.dynamic_pressure[keep]
    for dt, x, q in zip(np.diff(times), states[:-1], q_truth[:-1]):
        r, v = x[:3], x[3:6]
        v_air = v - np.array([-planet.rotation_rate * r[1], planet.rotation_rate * r[0], 0.0])
        altitude = np.linalg.norm(r) - planet.radius
        mach = np.linalg.norm(v_air) / air.speed_of_sound(max(altitude, 0.0))
        per_unit = 61.0 / x[6] * dt
        truth += q * float(zero_lift_axial_coefficient(mach)) * per_unit
        q_model = adapter.dynamic_pressure(0.0, x) / adapter.air_q_factor
        nominal = np.linalg.norm(v_air) / AXIAL_BASIS.speed_of_sound
        model += q_model * (0.6 + estimator.axial_correction(nominal)) * per_unit
        plain += q_model * 0.6 * per_unit
    return truth, model, plain


@pytest.fixture(scope="module")
def case_iv_ascent():
    """ours-IV-coast (tabular truth, simplified guidance), untimed, through max q and out of the air (150 s)."""
    from dataclasses import replace

    from ps_guidance.flight import CASES, fly
    return fly(replace(CASES["ours-IV-coast"], wall_budget_s=None), stop_time=150.0)


def test_in_flight_the_estimate_learns_the_case_iv_table(case_iv_ascent):
    """Case IV's truth flies the table (C_A 0.30 subsonic, 0.75 at M 1.1, 0.5 at M 2) against the guidance's
    constant 0.6: by 150 s the estimated model's axial drag along the flown path is the truth's to 3.5 %, where
    the uncorrected model is off by more than 15 %, and the thrust (nominal here) is not blamed. Measured +3.0 %
    (session 14; +1.75 % in session 13, when the fit took no thin-air sample and had the thrust 0.16 % low, which
    hid part of the transonic misfit of the Mach basis: +7–8 % of the impulse by 90 s in both)."""
    estimator = case_iv_ascent.engine.axial_estimator
    assert estimator is not None and estimator.samples > 80
    assert estimator.thrust_scale == pytest.approx(1.0, abs=2e-3)         # measured 0.99924 (0.9984 before)
    truth, model, plain = _drag_impulses(case_iv_ascent, 150.0)
    assert model == pytest.approx(truth, rel=0.035)
    assert abs(plain / truth - 1.0) > 0.15
    assert estimator.axial_correction(0.5) == pytest.approx(-0.3, abs=0.06)       # subsonic: 0.30 against 0.6


def test_in_flight_a_thrust_dispersion_is_learnt_as_thrust():
    """Dispersed seed 1: thrust +1.79 %, Isp −0.38 %, density −1.5 %, a wind jet, navigation noise, biased air data.
    The joint fit gets the thrust to 0.4 % and the axial drag along the path to 5 %."""
    from dataclasses import replace

    from ps_guidance.flight import case_named, fly
    case = case_named("ours-IV-coast-dispersed", 1)
    result = fly(replace(case, wall_budget_s=None), stop_time=150.0)
    estimator = result.engine.axial_estimator
    assert estimator.thrust_scale == pytest.approx(case.dispersions.thrust_scale, abs=4e-3)
    truth, model, plain = _drag_impulses(result, 150.0)
    assert model == pytest.approx(truth, rel=0.05)
    assert abs(model / truth - 1.0) < abs(plain / truth - 1.0) / 3.0


def test_by_the_cut_off_the_thin_air_has_fixed_the_thrust_and_the_hypersonic_axial_force():
    """Dispersed seed 12 (thrust −1.28 %, density −5.4 %, a wind jet, navigation noise) flown to just past its
    apogee cut-off (~325 s). The samples above ~70 km, at q of a few hundred Pa and less, pin the thrust to
    0.03 %; with it the hypersonic C_A that the climb out after the cut-off is predicted with (the last knot,
    M ≥ 8) is the table's 0.28 to 5 %. Session 13, which took no sample below 500 Pa, learnt s 0.17 % low and
    that C_A 24 % low (0.213), and under-predicted the apogee lost to drag by 1 km (docs/realtime.md)."""
    from dataclasses import replace

    from ps_guidance.flight import case_named, fly
    case = case_named("ours-IV-coast-dispersed", 12)
    result = fly(replace(case, wall_budget_s=None), stop_time=335.0)
    assert np.any(result.thrust[result.times > 300.0] == 0.0)          # cut off before the stop
    estimator = result.engine.axial_estimator
    assert estimator.thrust_scale == pytest.approx(case.dispersions.thrust_scale, abs=3e-4)   # measured 2.0e-4
    # the C_A the drag-loss prediction flies at the last state (M ~20, past the basis' last knot)
    hypersonic = result.engine.problem.axial_force_model(result.states[-1], np.array([0.0, 0.0, 0.0, 1.0]))[3]
    assert hypersonic == pytest.approx(0.28, rel=0.05)                                         # measured 0.2817


def test_a_previous_flights_estimate_is_the_prior_and_bad_priors_are_refused(tmp_path):
    """``prior_corrections`` (``EngineConfig.axial_prior``, ``fly --axial-prior``) is where the estimate starts and
    what the prior pulls to; a wrong-sized or non-finite prior is refused with a clear error."""
    import json

    from ps_guidance.commands.fly_cmd import with_axial_prior
    from ps_guidance.flight import CASES
    basis = MachBasis()
    prior = np.linspace(-0.3, 0.1, basis.size)
    estimator = AxialForceEstimator(basis, prior_corrections=prior)
    assert np.allclose(estimator.corrections, prior) and estimator.to_json()["prior_corrections"] == pytest.approx(prior)
    with pytest.raises(ValueError, match="one per knot"):
        AxialForceEstimator(basis, prior_corrections=[0.0, 1.0])
    with pytest.raises(ValueError, match="one per knot"):
        AxialForceEstimator(basis, prior_corrections=[np.nan] * basis.size)
    # a sample consistent with the prior does not move it
    _, samples = _synthetic_ascent(1.0, seed=1, noise=0.0)
    mach, _, thrust_dv, axial_dv, model_axial_dv = samples[40]
    estimator.update(np.zeros(3), thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, prior, mach)
    assert np.allclose(estimator.corrections, prior, atol=1e-9) and estimator.thrust_scale == pytest.approx(1.0)
    path = tmp_path / "flight.json"
    path.write_text(json.dumps({"axial_estimate": estimator.to_json()}))
    case = with_axial_prior(CASES["ours-IV-coast"], str(path))
    assert case.engine.axial_prior == pytest.approx(tuple(prior))
    path.write_text(json.dumps([0.1, 0.2]))
    with pytest.raises(ValueError, match="coefficients"):
        with_axial_prior(CASES["ours-IV-coast"], str(path))
    path.write_text(json.dumps(list(prior)))
    with pytest.raises(ValueError, match="no axial-force estimate"):
        with_axial_prior(CASES["ours-IV"], str(path))


def test_beyond_the_flown_mach_range_the_guidance_flies_the_estimate_at_the_frontier():
    """The posterior mean just ahead of the highest Mach sampled extrapolates the local slope (in the
    transonic rise it overshoots by far more than the prior's spread allows the truth to); what the guidance
    flies holds, beyond one knot spacing above the frontier, the prior's mean shifted by the estimate's
    deviation from it at the frontier, and is the posterior everywhere below."""
    basis, samples = _synthetic_ascent(1.0, seed=3)
    knots = basis.knots_xi
    for prior in (np.zeros(basis.size), np.linspace(-0.3, 0.1, basis.size)):
        estimator = AxialForceEstimator(basis, prior_corrections=prior)
        assert estimator.frontier_mach is None and np.array_equal(estimator.planning_corrections, estimator.corrections)
        corrections = estimator.planning_corrections
        for mach, residual, thrust_dv, axial_dv, model_axial_dv in samples:
            if mach > 1.15:
                break
            r = residual - axial_dv @ corrections         # the residual of the model it flies
            corrections = estimator.update(r, thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, corrections, mach)
        frontier = estimator.frontier_mach
        assert frontier == pytest.approx(max(m for m, *_ in samples if m <= 1.15))
        beyond = knots > np.log(frontier + basis.offset) + (knots[1] - knots[0])
        assert 0 < beyond.sum() < basis.size
        deviation = estimator.axial_correction(frontier) - float(basis.evaluate(prior.tolist(), frontier))
        assert np.allclose(corrections[beyond], np.clip(prior[beyond] + deviation, *estimator.bounds))
        assert np.array_equal(corrections[~beyond], estimator.corrections[~beyond])
        assert np.array_equal(estimator.to_json()["corrections"], estimator.corrections)
        assert estimator.to_json()["frontier_nominal_mach"] == frontier
        overshoot = float(np.max(np.abs(estimator.corrections[beyond] - corrections[beyond])))
        assert overshoot > 0.05          # the posterior's extrapolation that the hold removes
    # a non-finite sample changes nothing
    before = estimator.planning_corrections.copy()
    assert np.array_equal(estimator.update(residual, thrust_dv, axial_dv, model_axial_dv, 1.0, 1.0, before, np.nan), before)


@pytest.mark.parametrize("stop_time", [4.0])
def test_a_sample_taken_after_the_plan_is_published_is_the_sample_taken_before_the_solve(monkeypatch, stop_time):
    """``EngineConfig.axial_estimate_after_publish`` moves the axial sample of (previous, current) state out of
    the path from measurement to plan. It must still integrate the commands that flew the interval (the pair of
    plans before the swap), so its first sample is the immediate one to the bit; its cost is in the record's
    ``after_publish_cpu_s`` and not in the re-plan's timings."""
    from dataclasses import replace

    from ps_guidance.flight import CASES, fly
    from ps_guidance.realtime.engine import GuidanceEngine
    samples = {}
    original = GuidanceEngine._update_axial_estimate

    def recording(self, last, state, pair=None):
        original(self, last, state, pair)
        samples.setdefault(self.config.axial_estimate_after_publish, []).append(
            (state.time, self.axial_estimator.samples, self.axial_estimator.corrections.copy(),
             self.axial_estimator.thrust_scale))

    monkeypatch.setattr(GuidanceEngine, "_update_axial_estimate", recording)
    base = replace(CASES["ours-IV-coast"], wall_budget_s=None)
    flights = {}
    for deferred in (False, True):
        case = replace(base, engine=replace(base.engine, axial_estimate_after_publish=deferred))
        flights[deferred] = fly(case, stop_time=stop_time)
    before, after = samples[False], samples[True]
    first = next(k for k, row in enumerate(before) if row[1] > 0)          # the first cycle that took a sample
    assert after[first][:2] == before[first][:2]
    np.testing.assert_array_equal(after[first][2], before[first][2])
    assert after[first][3] == before[first][3]
    records = {key: [r for r in flight.engine.records if r.solved] for key, flight in flights.items()}
    assert all(r.after_publish_cpu_s == 0.0 for r in records[False])
    assert sum(r.after_publish_cpu_s > 0.0 for r in records[True]) >= len(records[True]) - 1
