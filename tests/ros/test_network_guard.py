"""The loopback rule: nothing of ours starts DDS unless discovery is confined to this host."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from ps_guidance.ros.dds_guard import (CYCLONEDDS_LOOPBACK_URI, NetworkGuardError, loopback_environment,
                                       loopback_problems, require_loopback)


def test_test_run_itself_is_on_loopback():
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert 10 <= int(os.environ["ROS_DOMAIN_ID"]) <= 99
    assert loopback_problems() == []


@pytest.mark.parametrize("change, expected", [
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
    ({"ROS_AUTOMATIC_DISCOVERY_RANGE": None}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
    ({"ROS_DOMAIN_ID": None}, "ROS_DOMAIN_ID"),
    ({"ROS_DOMAIN_ID": "230"}, "ROS_DOMAIN_ID"),
    ({"ROS_STATIC_PEERS": "192.168.1.20"}, "ROS_STATIC_PEERS"),
    ({"CYCLONEDDS_URI": "<CycloneDDS/>"}, "CYCLONEDDS_URI"),
])
def test_guard_refuses_unsafe_environments(change, expected):
    env = loopback_environment(42)
    for key, value in change.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    with pytest.raises(NetworkGuardError, match=expected):
        require_loopback(env)


def test_loopback_environment_is_accepted_and_pins_cyclone_to_lo():
    env = loopback_environment(42, base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "ROS_STATIC_PEERS": "x"})
    require_loopback(env)
    assert env["CYCLONEDDS_URI"] == CYCLONEDDS_LOOPBACK_URI
    assert 'name="lo"' in env["CYCLONEDDS_URI"] and "<AllowMulticast>false" in env["CYCLONEDDS_URI"]
    assert "ROS_STATIC_PEERS" not in env


@pytest.mark.parametrize("module", ["ps_guidance.ros.guidance_node", "sim_node.node",
                                    "ps_guidance.recording.recorder"])
def test_nodes_refuse_to_start_on_subnet_discovery(module, tmp_path):
    env = loopback_environment(42)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
    args = ["--output", str(tmp_path / "bag")] if module.endswith("recorder") else []
    result = subprocess.run([sys.executable, "-m", module, *args], env=env, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode != 0
    assert "refusing to start DDS" in result.stderr
    assert not (tmp_path / "bag").exists()


def test_venv_guard_defaults_discovery_to_localhost_for_any_interpreter():
    """The .pth installed by the set-up protects even a bare `python -c 'import rclpy'`."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "CYCLONEDDS_URI")}
    code = "import os; print(os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'], os.environ['ROS_DOMAIN_ID'])"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    discovery, domain = out.stdout.split()
    assert discovery == "LOCALHOST" and 0 <= int(domain) <= 101
