"""Yan (2006) Ch. III: NPSAT1 slew (optimum, bang-bang, warm start), PS law vs Riccati, eccentric RHC."""
from __future__ import annotations

import numpy as np
import pytest

from ps_guidance.problems.yan import magnetic_stabilization as mst
from ps_guidance.problems.yan import npsat1_slew as slew
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe
from ps_guidance.yan.slew_study import SlewStudy, field_maximum_time
from ps_guidance.yan.stabilization import compare_laws, disturbance_ratios, fly_stabilization, riccati_gain


@pytest.fixture(scope="module")
def study():
    return SlewStudy(32)


@pytest.fixture(scope="module")
def optimum(study):
    return study.optimum()


def test_rest_conditions():
    initial, final = slew.end_conditions()
    assert initial["w2"] == pytest.approx(-slew.ORBIT_RATE) and final["w2"] == pytest.approx(slew.ORBIT_RATE)
    assert field_maximum_time() == pytest.approx(1211.2, abs=5.0)    # our α_G0 puts t1 where Yan has it


def test_free_start_optimum_and_bang_bang(optimum):
    solution, figures = optimum
    assert solution.success
    assert figures["slew_time_s"] == pytest.approx(232.7, rel=0.01)      # Yan 232.7 s (ours 231.4 s)
    assert figures["start_s"] == pytest.approx(1098.4, abs=40.0)
    assert figures["switching_sign_agreement_saturated"] == 1.0          # m_i = -30 sign(s_i), Eqs. 3.36-3.38
    assert figures["saturated_node_fraction"] > 0.8
    assert min(figures["max_abs_q1"], figures["max_abs_q2"]) > 0.1       # not an eigen-axis slew


def test_warm_start_tracks_neighbouring_start_times(study, optimum):
    solution, figures = optimum
    t0 = figures["start_s"]
    anchored = study.solve_at(t0, solution, warm=True)
    assert anchored.success and anchored.iterations <= 2
    warm = study.solve_at(t0 + 5.75, anchored, warm=True)
    assert warm.success
    assert warm.objective == pytest.approx(figures["slew_time_s"], rel=0.01)   # T(t0) is flat near the optimum
    assert warm.phase().t0 == pytest.approx(t0 + 5.75)


def test_ps_law_agrees_with_riccati():
    result = compare_laws(case=1, points=30, repeats=1)
    assert result["max_relative_gain_difference"] < 0.01                 # note: 0.35 %


def test_lq_nlp_matches_riccati_cost():
    problem = mst.setup()
    solution = Solver(transcribe(problem, points=30)).solve()
    orbit = mst.Orbit(mst.magnetic.R_EARTH + mst.PERIGEE_ALTITUDE, 0.0)
    _, sol = riccati_gain(orbit, mst.INERTIA_CASES[1], 0.0, orbit.period)
    x0 = np.radians([30, 30, 30, 0.03, 0.03, 0.03])
    P0 = sol.y[:, -1].reshape(6, 6)
    assert solution.success
    assert solution.objective == pytest.approx(0.5 * x0 @ P0 @ x0, rel=0.02)


def test_disturbance_ratios():
    ratios = disturbance_ratios()
    assert ratios["yaw"] == pytest.approx(6.375) and ratios["roll"] == pytest.approx(2.601, abs=1e-3)


def test_eccentric_rhc_case2_below_one_degree_case1_larger():
    case2 = fly_stabilization(2, samples=220).figures      # 1.6 orbits: the forced librations are periodic
    case1 = fly_stabilization(1, samples=220).figures
    assert max(case2["max_abs_euler_last_orbit_deg"]) < 1.0
    assert max(case1["max_abs_euler_last_orbit_deg"]) > 3 * max(case2["max_abs_euler_last_orbit_deg"])
    assert case2["max_abs_dipole_last_orbit"] < case1["max_abs_dipole_last_orbit"] < mst.MAX_DIPOLE
