"""`ps-guidance solve` uses the registry's cold-start hook (App. E guess + bootstrap) for the Rea launches."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: regression values (our own solves, not thesis): same as tests/problems_rea/test_ascent_single_stage.py
#: and test_launch2d.py
CASES = {"rea_ascent_single_stage": (0.0418344, 2e-6), "rea_launch2d_radial_transverse": (0.9675354, 2e-5)}


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_solve_converges_from_nothing(name):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    run = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "solve", name, "--json"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    value, tolerance = CASES[name]
    assert report["success"] is True and report["problem"] == name and report["nodes"] == 20
    assert report["objective"] == pytest.approx(value, abs=tolerance)


def test_entry_solve_uses_initial_guess_hook_without_cold_start(monkeypatch):
    """A module with only ``initial_guess`` gets it as the first-solve guess."""
    from ps_guidance.problems import get
    entry = get("brachistochrone")
    module = entry.load()
    seen = []

    def initial_guess(problem, mesh):
        seen.append(mesh.describe())
        return None
    monkeypatch.setattr(module, "initial_guess", initial_guess, raising=False)
    solver, solution = entry.solve(12)
    assert seen and solution.success
