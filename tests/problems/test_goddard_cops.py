"""Goddard rocket, COPS normalised form (h0 = v0 = m0 = g0 = 1, T_max = 3.5, c = 0.5,
D = 310 v² exp(-500(h - 1)), m(tf) = 0.6, tf free, maximise h(tf)).
Value: h(tf) = 1.01283 h0 (Dolan, Moré & Munson 2004, COPS 3.0, Table 10.1); tolerance rel 1e-4
at <= 40 points as issue 3 states (the singular arc limits LGL to algebraic convergence).
Variant: ps_guidance/problems/goddard_cops.py."""
import pytest

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import Solver
from ps_guidance.transcription import transcribe

H_FINAL = 1.01283


@pytest.mark.parametrize("points,segments", [(40, 1), (20, 2), (13, 3)])
def test_final_altitude(points, segments):
    solution = Solver(transcribe(goddard_cops.setup(), points=points, segments=segments)).solve()
    assert solution.success
    assert solution.objective == pytest.approx(H_FINAL, rel=1e-4)
    ascent = solution.phase("ascent")
    assert ascent.final()["m"] == pytest.approx(goddard_cops.M_C, abs=1e-8)
    assert ascent.controls["T"][0] == pytest.approx(goddard_cops.T_MAX, rel=1e-3)   # full thrust first
    assert ascent.controls["T"][-1] == pytest.approx(0.0, abs=1e-3)                 # coast last
