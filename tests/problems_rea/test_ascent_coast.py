"""Burn–coast–burn formulation of the Table 8.1 problem (rea_ascent_single_stage_coast), modest mesh.

Regression band, not a thesis value: our solves at 20/8/10 points reached 0.04202 (t_f 1361 s) and 0.04236
(t_f 2607 s) — local optima where the coast phase shrinks and burn 2 carries the coast (docs/rea_problems.md);
the test pins what is robust: convergence, linked phases, the orbit, and an optimum at least as good as the
single-phase 20-node one (0.041834)."""
import numpy as np
import pytest

from ps_guidance.models import orbital_elements
from ps_guidance.problems.rea import REA_BY_NAME, ascent_single_stage_coast as bcb, solve_entry


@pytest.fixture(scope="module")
def solved():
    return solve_entry(REA_BY_NAME["rea_ascent_single_stage_coast"]).solution


def test_converges_with_linked_phases(solved):
    assert solved.success
    b1, coast, b2 = solved.phases
    assert b1.tf == pytest.approx(coast.t0, abs=1e-6) and coast.tf == pytest.approx(b2.t0, abs=1e-6)
    for a, b in ((b1, coast), (coast, b2)):
        for name in ("rx", "vy", "m"):
            assert a.states[name][-1] == pytest.approx(b.states[name][0], rel=1e-7)
    assert np.ptp(coast.states["m"]) < 1e-6 * bcb.MISSION.vehicle.initial_mass
    x = b2.final()
    el = orbital_elements([x["rx"], x["ry"], x["rz"]], [x["vx"], x["vy"], x["vz"]], bcb.MISSION.vehicle.planet.mu)
    assert el.radius == pytest.approx(bcb.MISSION.target.radius, abs=1.0)
    assert np.degrees(el.inclination) == pytest.approx(28.0, abs=1e-5)


def test_regression_band(solved):
    assert 0.04183 - 2e-5 <= solved.objective <= 0.0430
