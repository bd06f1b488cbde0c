"""Shared helpers for the DDS integration tests: real processes, bounded waits."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from contextlib import contextmanager

from ps_guidance.ros.processes import ManagedProcess, loopback_environment, python_module_argv, ros_args


def node_env() -> dict[str, str]:
    return loopback_environment(int(os.environ["ROS_DOMAIN_ID"]))


def demo_summary(case: str, bag, *options: str, timeout_s: float = 120.0, wall_timeout_s: float = 240.0) -> dict:
    """Run ``ps-guidance demo --case CASE --json`` as a real process tree (loopback DDS, this test's domain),
    bounded by the demo's own ``--timeout`` and a wall limit on the process; the JSON summary it printed last."""
    out = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "demo", "--case", case, "--json",
                          "--bag", str(bag), "--timeout", f"{timeout_s:g}", *options],
                         env=node_env(), capture_output=True, text=True, timeout=wall_timeout_s)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@contextmanager
def running(*specs: tuple[str, list[str]]):
    """Start ``(name, argv)`` processes; on exit stop each by PID (reverse order)."""
    procs: list[ManagedProcess] = []
    try:
        for name, argv in specs:
            procs.append(ManagedProcess(name, argv, node_env()))
        yield procs
    finally:
        for p in reversed(procs):
            p.stop(grace_s=5.0)


def guidance_argv(**params) -> list[str]:
    return python_module_argv("ps_guidance.ros.guidance_node", *ros_args(params))


def sim_argv(**params) -> list[str]:
    return python_module_argv("sim_node.node", *ros_args(params))


def wait_until(predicate, timeout_s: float, interval_s: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval_s)
    return predicate()
