"""Rea Table 3.1 single-stage Goddard, both thrust variants (regression values: seed note Appendix R)."""
import numpy as np
import pytest

from ps_guidance.problems.rea import goddard_single_stage, goddard_single_stage_thesis, solve_entry, REA_BY_NAME
from ps_guidance.problems.rea.checks import between_node_check


@pytest.fixture(scope="module")
def physical_80():
    return solve_entry(REA_BY_NAME["rea_goddard_single_stage"], 80).solution


def test_reference_r1_physical_thrust(physical_80):
    """R1 (seed note App. R, not thesis): h_f = 65.575 km ± 0.05 km, t_f ≈ 187.6 s, m_f = 2000 kg at N = 80."""
    sol = physical_80
    assert sol.success
    assert sol.objective == pytest.approx(goddard_single_stage.REFERENCE_VALUE, abs=goddard_single_stage.REFERENCE_TOLERANCE)
    assert sol.phase().tf == pytest.approx(goddard_single_stage.REFERENCE_FINAL_TIME, abs=0.5)
    assert sol.phase().states["m"][-1] == pytest.approx(2000.0, abs=0.01)


def test_bang_singular_coast(physical_80):
    """V14: full thrust, then a throttled (singular) arc, then T = 0 to apogee."""
    ph = physical_80.phase()
    u = ph.controls["T"] / goddard_single_stage.T_MAX
    t = ph.time / ph.tf
    assert np.all(u[t < 0.05] > 0.999)
    singular = (t > 0.2) & (t < 0.3)
    assert np.all((u[singular] > 0.05) & (u[singular] < 0.95))
    assert np.all(u[t > 0.8] < 1e-3)
    assert np.all(ph.controls["T"] >= -1e-6)


def test_between_nodes_physical(physical_80):
    """Open-loop truth flight of the N = 80 plan: final altitude within 5 m of the plan."""
    check = between_node_check(physical_80)
    assert abs(check.terminal_errors["altitude_m"]) < 5.0
    assert abs(check.terminal_errors["speed_m_s"]) < 0.5


def test_reference_r2_thesis_bounds():
    """R2 (seed note App. R, not thesis): -T_max <= T <= T_max, N = 20: h_f = 65.41 km ± 0.1, t_f = 185.0 s;
    the solver uses negative thrust (which adds mass)."""
    sol = solve_entry(REA_BY_NAME["rea_goddard_single_stage_thesis_bounds"]).solution
    assert sol.success
    assert sol.objective == pytest.approx(goddard_single_stage_thesis.REFERENCE_VALUE,
                                          abs=goddard_single_stage_thesis.REFERENCE_TOLERANCE)
    assert sol.phase().tf == pytest.approx(goddard_single_stage_thesis.REFERENCE_FINAL_TIME, abs=0.5)
    assert sol.phase().controls["T"].min() < -1e3
