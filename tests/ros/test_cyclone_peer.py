"""An independent DDS implementation (Cyclone DDS via its own Python API) reads our commands."""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from ps_guidance.ros.processes import ManagedProcess
from tests.ros.helpers import guidance_argv, node_env, running, sim_argv

READER = str(Path(__file__).with_name("cyclone_reader.py"))


def _outputs(processes) -> str:
    return "\n".join(f"--- {p.name} (pid {p.pid}, rc {p.proc.poll()}), last output:\n" + "\n".join(p.all_lines[-15:])
                     for p in processes)


def test_cyclone_client_reads_guidance_commands_off_the_wire():
    reader = ManagedProcess("cyclone", [sys.executable, READER, "--count", "60", "--timeout", "90"], node_env())
    procs = []
    try:
        reader.wait_for_line("CYCLONE_READY", 60.0)
        # The Cyclone reader sees the commands guidance publishes, WAITING until the sim's first state.
        with running(("guidance", guidance_argv(command_rate_hz=20.0)),
                     ("sim", sim_argv(t_final_s=100.0, mode="realtime", speed=4.0))) as procs:
            try:
                done = reader.wait_for_line("CYCLONE_DONE", 120.0)
            except (TimeoutError, RuntimeError) as error:
                raise AssertionError(f"{error}\n{_outputs((*procs, reader))}") from error
    finally:
        reader.stop()
    samples = [json.loads(line) for line in reader.all_lines if line.startswith("{")]
    assert int(done.split()[1]) == len(samples)
    # Seen in full suites only (sessions 7, 10, 11), never alone: the reader got only WAITING commands for its
    # 90 s, i.e. the guidance node never had a state from the sim (Fast DDS to Fast DDS, on rmw's SHM + UDP
    # transports), while Cyclone did get the guidance's commands. Say what each process printed.
    flying = [s for s in samples if s["status"] != 7]
    assert len(flying) >= 60, (f"{len(flying)} non-WAITING commands of {len(samples)} (domain "
                               f"{os.environ['ROS_DOMAIN_ID']})\n{_outputs((*procs, reader))}")
    burning = [s for s in samples if s["status"] == 0]      # STATUS_OK: full thrust
    assert burning, "no STATUS_OK command seen"
    for s in samples:
        assert s["frame_id"] == "eci"
        assert np.linalg.norm(s["direction"]) == pytest.approx(1.0, abs=1e-12)
        assert np.linalg.norm(s["attitude"]) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(s["vector"], np.multiply(s["thrust"], s["direction"]), atol=1e-9)
        assert s["controls"] == {}
    for s in burning:
        assert s["thrust"] == pytest.approx(15_000.0)
        np.testing.assert_allclose(s["direction"], [1.0, 0.0, 0.0], atol=1e-9)   # launch site on +X: straight up
    assert all(s["status"] in (0, 5, 7) for s in samples)    # OK, COAST, or WAITING before the first state
