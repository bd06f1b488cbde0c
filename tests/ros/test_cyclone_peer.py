"""An independent DDS implementation (Cyclone DDS via its own Python API) reads our commands."""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from ps_guidance.ros.processes import ManagedProcess
from tests.ros.helpers import guidance_argv, node_env, running, sim_argv, wait_until

READER = str(Path(__file__).with_name("cyclone_reader.py"))


def _outputs(processes) -> str:
    return "\n".join(f"--- {p.name} (pid {p.pid}, rc {p.proc.poll()}), last output:\n" + "\n".join(p.all_lines[-15:])
                     for p in processes)


def test_cyclone_client_reads_guidance_commands_off_the_wire(ros_node):
    from ps_guidance_msgs.msg import GuidanceCommand

    flying = []
    ros_node.create_subscription(GuidanceCommand, "/guidance/command",
                                 lambda msg: flying.append(msg.status) if msg.status != 7 else None, 100)
    procs, reader = [], None
    try:
        with running(("guidance", guidance_argv(command_rate_hz=20.0)),
                     ("sim", sim_argv(t_final_s=100.0, mode="realtime", speed=4.0))) as procs:
            # The Cyclone reader joins once guidance flies. Joining while the Fast DDS participants were still
            # discovering each other, it stalled them in 3 of 21 runs (sessions 7, 10, 11): Fast DDS logged
            # "Inconsistent TypeObject" for Cyclone's GuidanceCommand type, and then the sim never matched the
            # guidance's command writer (or the guidance the sim's state writer). A known limit of Fast DDS
            # 3.2.3 with Cyclone 11.0.1, written in the README; what this test checks is the wire format.
            assert wait_until(lambda: len(flying) > 0, 60.0), f"guidance never flew\n{_outputs(procs)}"
            reader = ManagedProcess("cyclone", [sys.executable, READER, "--count", "60", "--timeout", "60"],
                                    node_env())
            reader.wait_for_line("CYCLONE_READY", 60.0)
            try:
                done = reader.wait_for_line("CYCLONE_DONE", 90.0)
            except (TimeoutError, RuntimeError) as error:
                raise AssertionError(f"{error}\n{_outputs((*procs, reader))}") from error
    finally:
        if reader is not None:
            reader.stop()
    samples = [json.loads(line) for line in reader.all_lines if line.startswith("{")]
    assert int(done.split()[1]) == len(samples)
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
    unexpected = [(s["status"], s["reason"]) for s in samples if s["status"] not in (0, 5, 7)]
    assert not unexpected, unexpected[:5]                    # OK, COAST, or WAITING before the first state
