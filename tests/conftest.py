"""Test-wide set-up. DDS stays on loopback, on a domain private to this run.

The variables are set at import time, before any test module can import
rclpy or call ``rclpy.init()``; child processes inherit them.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.pop("PS_GUIDANCE_ALLOW_NETWORK", None)
os.environ.pop("ROS_STATIC_PEERS", None)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# 10..99, different for concurrent runs; overridable to debug one test.
os.environ["ROS_DOMAIN_ID"] = os.environ.get("PS_GUIDANCE_TEST_DOMAIN_ID", str(10 + os.getpid() % 90))
# the domain is chosen here, not defaulted by the venv guard: demos started by tests must keep it
os.environ.pop("PS_GUIDANCE_DOMAIN_DEFAULTED", None)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ps_guidance.ros.dds_guard import CYCLONEDDS_LOOPBACK_URI, require_loopback  # noqa: E402

os.environ["CYCLONEDDS_URI"] = CYCLONEDDS_LOOPBACK_URI
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
require_loopback()

REPO_ROOT = Path(__file__).resolve().parents[1]
