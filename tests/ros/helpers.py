"""Shared helpers for the DDS integration tests: real processes, bounded waits."""
from __future__ import annotations

import os
import time
from contextlib import contextmanager

from ps_guidance.ros.processes import ManagedProcess, loopback_environment, python_module_argv, ros_args


def node_env() -> dict[str, str]:
    return loopback_environment(int(os.environ["ROS_DOMAIN_ID"]))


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
