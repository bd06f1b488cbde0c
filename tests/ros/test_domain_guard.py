"""The venv guard's default domain is marked, so concurrent demos each take a private domain instead.

Fresh interpreters of the venv (no rclpy, no DDS) show what the installed .pth does at start-up;
``choose_domain_id`` is checked directly against the environments it can meet.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

from ps_guidance.commands.demo_cmd import GUARD_DEFAULTED_DOMAIN_VARIABLE, choose_domain_id
from ps_guidance.ros.dds_guard import DEFAULT_DOMAIN_ID
from ps_guidance.ros.processes import private_domain_id

# What a fresh interpreter sees once the guard has run, and what the demo would choose there.
REPORT_CODE = ("import json, os; from ps_guidance.commands.demo_cmd import choose_domain_id; "
               "print(json.dumps({'pid': os.getpid(), 'domain': os.environ.get('ROS_DOMAIN_ID'), "
               f"'marker': os.environ.get({GUARD_DEFAULTED_DOMAIN_VARIABLE!r}), "
               "'discovery': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'), "
               "'demo_domain': choose_domain_id(os.environ)}))")


def _fresh_interpreter(**domain_env: str) -> dict:
    # Start from this run's environment minus everything the guard decides, as a user's shell would.
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_DOMAIN_ID", GUARD_DEFAULTED_DOMAIN_VARIABLE, "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    env.update(domain_env)
    out = subprocess.run([sys.executable, "-c", REPORT_CODE], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_guard_defaults_the_domain_and_marks_that_it_did():
    seen = _fresh_interpreter()
    assert seen["discovery"] == "LOCALHOST"
    assert seen["domain"] == str(DEFAULT_DOMAIN_ID) == "77"
    assert seen["marker"] == seen["domain"]
    # so the demo takes the interpreter's PID-derived domain, not the shared default
    assert seen["demo_domain"] == private_domain_id(seed=seen["pid"])


def test_guard_keeps_a_user_domain_unmarked():
    seen = _fresh_interpreter(ROS_DOMAIN_ID="12")
    assert seen["domain"] == "12" and seen["marker"] is None
    assert seen["demo_domain"] == 12


def test_demo_replaces_only_a_domain_still_at_the_guards_default():
    marker = GUARD_DEFAULTED_DOMAIN_VARIABLE
    assert choose_domain_id({"ROS_DOMAIN_ID": "77", marker: "77"}) == private_domain_id()
    assert choose_domain_id({}) == private_domain_id()
    assert choose_domain_id({"ROS_DOMAIN_ID": "12"}) == 12
    # a parent (tests/conftest.py) that set its own domain after its guard ran passes the old marker on
    assert choose_domain_id({"ROS_DOMAIN_ID": "12", marker: "77"}) == 12
