"""A runner killed outright (SIGKILL, as ``subprocess.run(timeout=)`` does) must not leave its nodes running.

ManagedProcess children bind themselves to their parent (PR_SET_PDEATHSIG); this kills a real runner and
checks, by PID, that its child is gone within a bounded wait. No DDS traffic is made.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

from tests.ros.helpers import node_env

# The child: what every node entry point does first, then idle (bounded, in case the binding failed).
CHILD = "from ps_guidance.ros.processes import end_with_parent; import time; " \
        "print('bound', end_with_parent(), flush=True); time.sleep(60)"

RUNNER = textwrap.dedent(f"""
    import sys, time
    from ps_guidance.ros.processes import ManagedProcess, loopback_environment
    child = ManagedProcess("child", [sys.executable, "-c", {CHILD!r}], loopback_environment({{domain}}))
    line = child.wait_for_line("bound", 30)
    print(child.pid, line, flush=True)
    time.sleep(60)
""")


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_a_killed_runner_takes_its_nodes_with_it():
    env = node_env()
    runner = subprocess.Popen([sys.executable, "-c", RUNNER.replace("{domain}", env["ROS_DOMAIN_ID"])], env=env,
                              stdout=subprocess.PIPE, text=True)
    child_pid = None
    try:
        pid_text, status = runner.stdout.readline().split(maxsplit=1)     # bounded by the runner's own 30 s wait
        child_pid = int(pid_text)
        assert status.strip() == "bound True"
        assert _alive(child_pid)
        os.kill(runner.pid, signal.SIGKILL)
        runner.wait(timeout=10)
        deadline = time.monotonic() + 10.0
        while _alive(child_pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(child_pid), "the child outlived its killed runner"
    finally:
        if runner.poll() is None:
            os.kill(runner.pid, signal.SIGKILL)
            runner.wait(timeout=10)
        if child_pid is not None and _alive(child_pid):
            os.kill(child_pid, signal.SIGKILL)


def test_an_unmanaged_process_is_not_bound():
    from ps_guidance.ros.processes import end_with_parent
    assert end_with_parent({}) is False
