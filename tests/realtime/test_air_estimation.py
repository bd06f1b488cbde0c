"""Air data in flight: the truth's air-data sensor, the density estimator, and the planner flying the estimate.

Math/unit level; the closed-loop figures (dispersed flights with and without air data) are in docs/realtime.md
("Air data", session 8) and come from bench/bench_realtime.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from ps_guidance.models import (AIR_DATA_AIRSPEED, AIR_DATA_DYNAMIC_PRESSURE, AIR_DATA_READINGS, EARTH_REA,
                                REA_SINGLE_STAGE_GUIDANCE, AirDataSensor, AltitudeWindProfile, Dispersions,
                                UsStandardAtmosphere1976, launch_initial_state)
from ps_guidance.realtime.estimation import AirDensityEstimator
from ps_guidance.realtime.types import OPTIONAL_READINGS, MeasuredState


def _climbing_state(altitude_m: float, speed_m_s: float) -> np.ndarray:
    start = launch_initial_state(REA_SINGLE_STAGE_GUIDANCE.launch_site, EARTH_REA)
    up = start.position / np.linalg.norm(start.position)
    r = up * (EARTH_REA.radius + altitude_m)
    return np.concatenate([r, start.velocity + speed_m_s * up, [3e5]])


def test_the_sensor_reads_the_truth_air_with_wind_and_density():
    """Without noise the readings are the truth's q = rho V_rel^2 / 2 (dispersed density, co-rotating air, wind)
    and |V_rel|; rho = 2 q / V^2 then recovers the truth's density exactly, whatever the wind."""
    wind = AltitudeWindProfile([0.0, 1e4, 1e6], [30.0, 30.0, 30.0], [-10.0, -10.0, -10.0], EARTH_REA.radius)
    truth = Dispersions(density_scale=1.07, wind=wind)
    air = UsStandardAtmosphere1976()
    x = _climbing_state(9e3, 250.0)
    sensor = AirDataSensor(q_sigma=0.0, airspeed_sigma=0.0)
    readings = sensor.readings(0.0, x, EARTH_REA, air, truth, np.random.default_rng(0))
    omega = EARTH_REA.rotation_rate
    w = wind(0.0, *x[:3])
    v_rel = x[3:6] - np.array([-omega * x[1], omega * x[0], 0.0]) - np.asarray(w)
    rho = air.density(np.linalg.norm(x[:3]) - EARTH_REA.radius) * 1.07
    assert readings[AIR_DATA_DYNAMIC_PRESSURE] == pytest.approx(0.5 * rho * v_rel @ v_rel, rel=1e-12)
    assert readings[AIR_DATA_AIRSPEED] == pytest.approx(np.linalg.norm(v_rel), rel=1e-12)
    recovered = 2.0 * readings[AIR_DATA_DYNAMIC_PRESSURE] / readings[AIR_DATA_AIRSPEED] ** 2
    assert recovered == pytest.approx(rho, rel=1e-12)
    # no reading in thin air (below the sensor's floor)
    assert sensor.readings(0.0, _climbing_state(80e3, 2000.0), EARTH_REA, air, truth, np.random.default_rng(0)) == {}


def test_the_sensor_noise_and_bias_are_what_it_says():
    sensor = AirDataSensor(q_sigma=0.01, airspeed_sigma=0.005, q_bias=0.02)
    air, truth, x = UsStandardAtmosphere1976(), Dispersions(), _climbing_state(9e3, 250.0)
    exact = AirDataSensor(q_sigma=0.0, airspeed_sigma=0.0).readings(0.0, x, EARTH_REA, air, truth, None)
    rng = np.random.default_rng(1)
    draws = [sensor.readings(0.0, x, EARTH_REA, air, truth, rng) for _ in range(4000)]
    q = np.array([d[AIR_DATA_DYNAMIC_PRESSURE] for d in draws]) / exact[AIR_DATA_DYNAMIC_PRESSURE] - 1.0
    v = np.array([d[AIR_DATA_AIRSPEED] for d in draws]) / exact[AIR_DATA_AIRSPEED] - 1.0
    assert q.mean() == pytest.approx(0.02, abs=0.001) and q.std() == pytest.approx(0.01, rel=0.05)
    assert v.mean() == pytest.approx(0.0, abs=0.0003) and v.std() == pytest.approx(0.005, rel=0.05)


def test_the_estimator_converges_on_the_flown_density_and_ignores_bad_readings():
    rng = np.random.default_rng(2)
    estimator = AirDensityEstimator()
    truth_scale, model_rho = 0.92, 0.4
    for _ in range(60):
        airspeed = 300.0 * (1.0 + 0.005 * rng.normal())
        q = 0.5 * truth_scale * model_rho * 300.0 ** 2 * (1.0 + 0.01 * rng.normal())
        estimator.update(q, airspeed, model_rho)
    assert estimator.samples == 60
    assert estimator.scale == pytest.approx(truth_scale, rel=0.006)
    before = estimator.scale
    for q, airspeed, rho in ((math.nan, 300.0, model_rho), (1.8e4, math.inf, model_rho), (500.0, 100.0, 0.1),
                             (1.8e4, 300.0, 0.0), (1.8e4 * 5.0, 300.0, model_rho), (1.8e4, 0.0, model_rho)):
        assert estimator.update(q, airspeed, rho) == before      # NaN, below min_q, no air, outlier, zero speed
    assert estimator.samples == 60


def test_the_wind_factor_follows_the_airspeed_and_resets_without_readings():
    """(V_air / |V - Omega x R|)^2: a 5 % higher airspeed than the wind-free model's is 10.25 % more q; it is
    tracked within a few readings (a jet passes in seconds) and returns to 1 when the readings stop."""
    estimator = AirDensityEstimator()
    model_rho, model_speed = 0.4, 300.0
    for airspeed in [300.0] * 5 + [315.0] * 6:
        q = 0.5 * model_rho * airspeed ** 2
        estimator.update(q, airspeed, model_rho, model_speed)
    assert estimator.q_factor == pytest.approx(1.05 ** 2, rel=0.02)
    assert estimator.scale == pytest.approx(1.0, rel=1e-12)        # the density is not the wind
    estimator.update(math.nan, math.nan, model_rho, model_speed)
    assert estimator.q_factor == 1.0 and estimator.scale == pytest.approx(1.0)


def test_a_slower_wind_factor_trades_noise_for_lag():
    """The burn–coast–burn engine averages the wind factor over ~5 readings (forgetting 0.8) instead of 2–3 (0.5):
    with 0.5 % airspeed noise the factor's reading-to-reading steps shrink to about a third (the steps that make
    q-bucket re-solves hard, session 19), and a 10 % step in the true factor is still 89 % tracked after 10
    readings."""
    model_rho, model_speed, rng = 0.4, 300.0, np.random.default_rng(3)
    noise = 1.0 + 0.005 * rng.normal(size=400)

    def factors(forgetting, airspeeds):
        estimator = AirDensityEstimator(wind_forgetting=forgetting)
        out = []
        for airspeed in airspeeds:
            estimator.update(0.5 * model_rho * airspeed ** 2, airspeed, model_rho, model_speed)
            out.append(estimator.q_factor)
        return np.array(out)

    fast, slow = factors(0.5, model_speed * noise), factors(0.8, model_speed * noise)
    # white noise through the forgetting mean y_k = f y_(k-1) + (1 - f) x_k, once settled: the steps
    # y_k - y_(k-1) = (1 - f)(x_k - y_(k-1)) have std ∝ (1 - f) sqrt(2 / (1 + f)); 0.8 against 0.5: 0.365
    ratio = np.std(np.diff(slow[50:])) / np.std(np.diff(fast[50:]))
    assert ratio == pytest.approx(0.2 * math.sqrt(2 / 1.8) / (0.5 * math.sqrt(2 / 1.5)), rel=0.1)
    step = factors(0.8, [model_speed] * 20 + [model_speed * math.sqrt(1.1)] * 10)
    assert step[-1] - 1.0 == pytest.approx(0.1 * (1.0 - 0.8 ** 10) / (1.0 - 0.8 ** 30), rel=1e-9)
    assert step[-1] - 1.0 > 0.089


def test_the_wind_line_follows_a_ramp_without_lag_at_the_noise_of_a_slower_mean():
    """``wind_trend``: the factor as a line fitted with forgetting 0.9 (:class:`ForgettingLine`). On a ramp of
    0.5 %/s (a climb into a jet) a mean lags by f / (1 − f) readings (0.8: 4 s, 2 % of q); the line does not. Its
    reading-to-reading steps under 0.5 % airspeed noise are those of the 0.8 mean (within 15 %)."""
    model_rho, model_speed = 0.4, 300.0

    def factors(airspeeds, **options):
        estimator = AirDensityEstimator(**options)
        out = []
        for k, airspeed in enumerate(airspeeds):
            estimator.update(0.5 * model_rho * airspeed ** 2, airspeed, model_rho, model_speed, time=10.0 + k)
            out.append(estimator.q_factor)
        return np.array(out)

    ramp = model_speed * np.sqrt(1.0 + 0.005 * np.arange(40))          # the factor itself ramps linearly
    truth = 1.0 + 0.005 * 39
    assert factors(ramp, wind_forgetting=0.9, wind_trend=True)[-1] == pytest.approx(truth, abs=1e-9)
    assert truth - factors(ramp, wind_forgetting=0.8)[-1] == pytest.approx(0.005 * 4, rel=0.02)
    noisy = model_speed * (1.0 + 0.005 * np.random.default_rng(4).normal(size=400))
    line = np.std(np.diff(factors(noisy, wind_forgetting=0.9, wind_trend=True)[50:]))
    mean = np.std(np.diff(factors(noisy, wind_forgetting=0.8)[50:]))
    assert line == pytest.approx(mean, rel=0.15)
    # no reading: back to 1, and the line starts afresh
    estimator = AirDensityEstimator(wind_forgetting=0.9, wind_trend=True)
    estimator.update(0.5 * model_rho * 330.0 ** 2, 330.0, model_rho, model_speed, time=1.0)
    estimator.update(math.nan, math.nan, model_rho, model_speed, time=2.0)
    assert estimator.q_factor == 1.0
    estimator.update(0.5 * model_rho * 300.0 ** 2, 300.0, model_rho, model_speed, time=3.0)
    assert estimator.q_factor == pytest.approx(1.0, abs=1e-12)


def test_the_engine_builds_its_air_estimator_with_the_configured_wind_forgetting():
    from ps_guidance.realtime.engine import EngineConfig, GuidanceEngine
    from ps_guidance.realtime.goddard_guidance import GoddardGuidanceProblem
    adapter = GoddardGuidanceProblem()
    assert GuidanceEngine(adapter, EngineConfig()).air_estimator.wind_forgetting == 0.5
    assert GuidanceEngine(adapter, EngineConfig(wind_factor_forgetting=0.8)).air_estimator.wind_forgetting == 0.8
    assert GuidanceEngine(adapter, EngineConfig(wind_factor_trend=True)).air_estimator.wind_trend
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match="wind_forgetting"):
            GuidanceEngine(adapter, EngineConfig(wind_factor_forgetting=bad))


def test_a_missing_air_data_reading_does_not_reject_the_state():
    """NaN in an optional reading is 'no reading' (the estimator skips it); NaN in a state is still rejected."""
    assert OPTIONAL_READINGS == AIR_DATA_READINGS
    base = dict(time=10.0, position=np.ones(3) * 6.4e6, velocity=np.zeros(3), mass=3e5)
    assert MeasuredState(**base, extra={AIR_DATA_DYNAMIC_PRESSURE: math.nan, AIR_DATA_AIRSPEED: 300.0}) \
        .invalid_reason() is None
    assert MeasuredState(**base, extra={"cart_position[m]": math.nan}).invalid_reason() is not None


def test_the_planner_flies_the_estimated_air_in_its_predictions_and_its_nlp():
    """``set_air`` scales the guidance model's q (predictions, drag loss, fallback) but not the planned air the
    estimator compares against, and reaches the NLP's runtime parameters at the next configure; the NLP's
    constraints at a fixed point move with each parameter."""
    import casadi as ca
    from ps_guidance.realtime.ascent_guidance import AIR_DENSITY, NEAR_Q_FACTOR, AscentGuidanceProblem
    from ps_guidance.flight.cases import OURS_GUIDANCE
    adapter = AscentGuidanceProblem(REA_SINGLE_STAGE_GUIDANCE, OURS_GUIDANCE)
    x = _climbing_state(9e3, 250.0)
    state = MeasuredState(time=40.0, position=x[:3], velocity=x[3:6], mass=float(x[6]))
    q_nominal, planned = adapter.dynamic_pressure(40.0, x), adapter.planned_air(state)
    assert 0.5 * planned[0] * planned[1] ** 2 == pytest.approx(q_nominal, rel=1e-12)
    adapter.set_air(0.9, 1.1)
    assert adapter.dynamic_pressure(40.0, x) == pytest.approx(0.9 * 1.1 * q_nominal, rel=1e-12)
    assert adapter.planned_air(state) == planned
    solver = adapter.solver
    index = solver.transcribed.runtime_index[AIR_DENSITY]
    adapter.apply_estimates(solver)
    assert solver.parameter_values[index] == pytest.approx(0.9)
    assert solver.parameter_values[solver.transcribed.runtime_index[NEAR_Q_FACTOR]] == pytest.approx(1.1)
    # the NLP's constraints at one point, with the parameter at 1 and at 0.9: the air-dependent rows move
    tp = solver.transcribed
    g = ca.Function("g", [tp.nlp["x"], tp.nlp["p"]], [tp.nlp["g"]])
    w = np.asarray(tp.x0, dtype=float).ravel()
    nominal = np.ones_like(np.asarray(solver.parameter_values, dtype=float))
    nominal[:] = solver.parameter_values
    nominal[index] = nominal[solver.transcribed.runtime_index[NEAR_Q_FACTOR]] = 1.0
    g1 = np.asarray(g(w, nominal)).ravel()
    for name, value in ((AIR_DENSITY, 0.9), (NEAR_Q_FACTOR, 1.1)):
        moved = nominal.copy()
        moved[solver.transcribed.runtime_index[name]] = value
        changed = np.abs(np.asarray(g(w, moved)).ravel() - g1) > 1e-9 * (1.0 + np.abs(g1))
        assert 0 < changed.sum() < changed.size / 2, name     # some rows move, most (defects of R, m, ...) not
