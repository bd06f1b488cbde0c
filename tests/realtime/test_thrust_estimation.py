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
