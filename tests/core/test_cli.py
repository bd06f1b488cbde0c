"""`ps-guidance problems` and `ps-guidance solve ... --json`, run as subprocesses."""
import json
import os
import subprocess
import sys
from pathlib import Path

from ps_guidance.problems import REGISTRY

REPO = Path(__file__).resolve().parents[2]
STABLE_KEYS = {"problem", "nodes", "objective", "status", "success", "iterations", "build_time_s",
               "solve_time_s", "max_defect"}


def _run(*args):
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "ps_guidance.cli", *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=120)


def test_problems_lists_every_registered_problem():
    result = _run("problems")
    assert result.returncode == 0, result.stderr
    problems, flights = result.stdout.split("flights and closed-loop scenarios")
    listed = {line.split()[0] for line in problems.splitlines() if line.startswith("  ")}
    assert listed == set(REGISTRY)
    from ps_guidance.commands.fly_cmd import flight_names
    assert {line.split()[0] for line in flights.splitlines() if line.startswith("  ")} == set(flight_names())


def test_solve_json_has_the_stable_keys():
    result = _run("solve", "brachistochrone", "--nodes", "12", "--segments", "2", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert STABLE_KEYS <= set(report)
    assert report["problem"] == "brachistochrone" and report["nodes"] == 12 and report["segments"] == 2
    assert report["status"] == "SOLVED" and report["success"] is True
    assert abs(report["objective"] - 0.312480130708665) < 1e-6
    assert report["max_defect"] < 1e-6 and report["iterations"] > 0
    assert report["build_time_s"] > 0 and report["solve_time_s"] > 0


def test_unknown_problem_fails_cleanly():
    result = _run("solve", "no_such_problem", "--json")
    assert result.returncode == 2
    assert "unknown problem" in result.stdout


def test_plot_writes_a_file(tmp_path):
    target = tmp_path / "di.png"
    result = _run("solve", "double_integrator", "--plot", str(target))
    assert result.returncode == 0, result.stderr
    assert target.stat().st_size > 1000
