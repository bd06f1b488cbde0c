"""The 3-D plan flown between the nodes on the truth model with the *tabular* aerodynamics (Rea's Case II
mismatch, Ch. 8): the plan holds q at its LGL nodes only, and the aero mismatch moves the open-loop orbit.
Figures measured with these settings are in docs/rea_problems.md ("Between-node check")."""
import pytest

from ps_guidance.models import TabularAerodynamics
from ps_guidance.problems.rea import ascent_single_stage as single
from ps_guidance.problems.rea.checks import between_node_check, mission_of
from ps_guidance.problems.rea.guess import cold_start


@pytest.fixture(scope="module")
def plan():
    solution = cold_start(single, 20).solution          # D method: the guidance transcription
    assert solution.success
    return solution


@pytest.fixture(scope="module")
def flights(plan):
    return between_node_check(plan), between_node_check(plan, truth_aero=TabularAerodynamics())


def test_mission_found_from_the_problem_name(plan):
    assert mission_of(plan) is single.MISSION


def test_q_is_held_at_the_nodes_and_violated_between_them(flights):
    for flight in flights:
        assert flight.node_max_dynamic_pressure <= 15_000.0 * (1 + 1e-5)
        assert flight.max_dynamic_pressure > 1.1 * flight.node_max_dynamic_pressure   # measured 18.8 / 19.5 kPa
        assert flight.sensed_acceleration_violation_g < 0.05                           # 4.015 / 4.020 g


def test_tabular_truth_moves_the_open_loop_orbit(flights):
    simplified, tabular = flights
    # Same open-loop thrust history -> same propellant used, whatever the aerodynamics.
    assert tabular.terminal_errors["final_mass_fraction"] == pytest.approx(
        simplified.terminal_errors["final_mass_fraction"], rel=1e-6)
    # Rea's Case II finding: the aero mismatch moves the final altitude by tens of km (ours +85 vs +20 km;
    # Rea's own table moved it -155 km, docs) while inclination barely changes.
    shift = tabular.terminal_errors["altitude_m"] - simplified.terminal_errors["altitude_m"]
    assert abs(shift) > 20_000.0
    assert abs(tabular.terminal_errors["inclination_deg"]) < 0.1
    assert tabular.max_dynamic_pressure > simplified.max_dynamic_pressure


def test_kepler_coast_gap_is_flown_engine_off():
    """The burn–coast–burn plan has no nodes on its Kepler coast (a gap between `glide` and `burn2`): the
    check flies that gap on the truth model with the engine off instead of restarting burn 2 at the wrong
    time from the glide's end state."""
    import numpy as np

    from ps_guidance.problems.rea import REA_BY_NAME, solve_entry

    solution = solve_entry(REA_BY_NAME["rea_ascent_single_stage_coast"]).solution
    assert solution.success
    glide, burn2 = solution.phases[1], solution.phases[2]
    assert burn2.t0 - glide.tf > 1000.0                       # measured 1580 s
    check = between_node_check(solution)
    flown = check.flown
    on_coast = (flown["time"] > glide.tf + 1.0) & (flown["time"] < burn2.t0 - 1.0)
    assert on_coast.sum() >= 20
    assert np.all(flown["thrust"][on_coast] == 0.0)
    assert flown["altitude"][on_coast].min() > 120e3          # above the coast's floor (measured 127.5 km)
    assert np.all(np.diff(flown["time"]) >= 0.0)
    assert check.terminal_errors["final_mass_fraction"] == pytest.approx(
        check.terminal_errors["planned_mass_fraction"], rel=1e-6)
    assert abs(check.terminal_errors["inclination_deg"]) < 0.1   # measured -0.023 deg open loop
