"""Two-phase problem with a state jump: Rea's two-stage Goddard rocket in real units (m, kg, N, s)
(Rea 2001, Ch. 3.3, Table 3.2; thrust 0 <= T <= T_max). Stage 1: 20 points, stage 2: 30 points
(the thesis' node counts).

Value: h(tf) = 184.42 km, staging t_s = 68.9 s, t_f = 305.5 s, staging at h ≈ 13.6 km, V ≈ 184 m/s.
Source: regression values R3 of shared/notes/seed-rea-launch-guidance.md (independent CasADi/IPOPT solve
of the same formulation; the thesis itself reports figures only). Tolerance ±0.5 km as stated there.
Variant: ps_guidance/problems/goddard_two_stage.py.
"""
import pytest

from ps_guidance.problems import goddard_two_stage as model
from ps_guidance.solve import Solver, check_accuracy
from ps_guidance.transcription import Mesh, PhaseMesh, transcribe


@pytest.fixture(scope="module")
def solved():
    problem = model.setup()
    transcribed = transcribe(problem, Mesh.of(stage1=PhaseMesh.uniform(20), stage2=PhaseMesh.uniform(30)))
    return transcribed, Solver(transcribed).solve()


def test_final_altitude_and_times(solved):
    _, solution = solved
    assert solution.success
    assert solution.objective == pytest.approx(184.42e3, abs=0.5e3)            # m
    stage1, stage2 = solution.phase("stage1"), solution.phase("stage2")
    assert stage1.tf == pytest.approx(68.9, abs=0.5)                           # s
    assert stage2.tf == pytest.approx(305.5, abs=1.0)                          # s
    assert stage1.final()["R"] - model.R_P == pytest.approx(13.6e3, abs=0.3e3)  # m
    assert stage1.final()["V"] == pytest.approx(184.0, abs=2.0)                # m/s


def test_knot_respects_the_mass_jump_and_continuity(solved):
    _, solution = solved
    stage1, stage2 = solution.phase("stage1"), solution.phase("stage2")
    assert stage2.t0 == pytest.approx(stage1.tf, abs=1e-9)
    assert stage2.initial()["R"] == pytest.approx(stage1.final()["R"], abs=1e-3)
    assert stage2.initial()["V"] == pytest.approx(stage1.final()["V"], abs=1e-6)
    # Stage 1 burns to its dry mass (1200 kg structure + 2000 kg upper stage), then drops 1200 kg.
    assert stage1.final()["m"] == pytest.approx(3200.0, abs=1e-3)
    assert stage2.initial()["m"] == pytest.approx(2000.0, abs=1e-9)
    assert stage1.final()["m"] - stage2.initial()["m"] == pytest.approx(1200.0, abs=1e-3)


def test_real_units_between_nodes(solved):
    # Real-unit problem, automatic + declared scales: the re-integrated trajectory stays within a
    # few 1e-3 of the state scales (metres: scale 1e5 -> a few hundred metres at worst).
    transcribed, solution = solved
    report = check_accuracy(solution, transcribed, samples=15)
    assert report.max_error < 1e-2
