"""Nodes take their parameters from YAML (--params-file) and reject bad ones at start with a clear error."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ps_guidance.ros.processes import ManagedProcess
from tests.ros.helpers import node_env

CONFIG = Path(__file__).resolve().parents[2] / "config"


def test_guidance_node_starts_from_its_parameter_file():
    argv = [sys.executable, "-m", "ps_guidance.ros.guidance_node", "--ros-args", "--params-file",
            str(CONFIG / "guidance_node.yaml")]
    proc = ManagedProcess("guidance", argv, node_env())
    try:
        assert "law=vertical_ascent" in proc.wait_for_line("guidance_node up", 60.0)
    finally:
        proc.stop()


def test_malformed_parameters_stop_the_node_with_every_problem_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("sim_node:\n  ros__parameters:\n    cycle_s: -1.0\n    mode: warp\n    scenario: vertical_ascent\n")
    out = subprocess.run([sys.executable, "-m", "sim_node.node", "--ros-args", "--params-file", str(bad)],
                         env=node_env(), capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "cycle_s: -1.0 is below the minimum" in out.stderr and "'warp' is not one of" in out.stderr
    out = subprocess.run([sys.executable, "-m", "ps_guidance.ros.guidance_node", "--ros-args", "-p",
                          "command_rate_hz:=0.0"], env=node_env(), capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "command_rate_hz" in out.stderr
