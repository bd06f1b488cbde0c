"""`ros2 run ps_guidance guidance_node` / `ros2 run sim_node sim_node` would find our executables.

The lookup is the one ros2run does: ament_index_python.get_package_prefix(pkg),
then <prefix>/lib/<pkg>/<exe> must be an executable file.
"""
from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from tests.ros.helpers import node_env

EXECUTABLES = [("ps_guidance", "guidance_node"), ("ps_guidance", "bag_recorder"), ("sim_node", "sim_node")]


@pytest.mark.parametrize("package, executable", EXECUTABLES)
def test_ament_index_finds_executable(package, executable):
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    prefix = Path(get_package_prefix(package))
    exe = prefix / "lib" / package / executable
    assert exe.is_file() and os.access(exe, os.X_OK), exe
    manifest = ET.parse(Path(get_package_share_directory(package)) / "package.xml").getroot()
    assert manifest.findtext("name") == package
    assert manifest.find("export/build_type").text == "ament_python"


def test_interface_package_is_in_the_index():
    from ament_index_python.packages import get_package_share_directory, get_resources

    assert "ps_guidance_msgs" in get_resources("rosidl_interfaces")
    share = Path(get_package_share_directory("ps_guidance_msgs"))
    for name in ("VehicleState", "GuidanceCommand", "GuidancePlan"):
        assert (share / "msg" / f"{name}.msg").is_file()
        assert (share / "msg" / f"{name}.json").is_file()   # type description with the RIHS01 hash


def test_ros_run_stand_in_starts_the_installed_executable():
    """ps-guidance ros-run does what `ros2 run` does, and the started node is real."""
    from ps_guidance.ros.processes import ManagedProcess

    argv = [sys.executable, "-m", "ps_guidance.cli", "ros-run", "ps_guidance", "guidance_node"]
    proc = ManagedProcess("ros-run", argv, node_env())
    try:
        assert "guidance_node up" in proc.wait_for_line("guidance_node up", 60.0)
    finally:
        proc.stop()
    missing = subprocess.run([sys.executable, "-m", "ps_guidance.cli", "ros-run", "ps_guidance", "nope"],
                             capture_output=True, text=True, timeout=60, env=node_env())
    assert missing.returncode == 1 and "No executable found" in missing.stderr


def test_regular_wheel_carries_the_ros_layout(tmp_path):
    """A non-editable `pip install .` would install the same layout (checked inside the built wheel)."""
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-w", str(tmp_path), str(root)], check=True, timeout=300, capture_output=True)
    wheel = next(tmp_path.glob("ps_guidance-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    data = "ps_guidance-0.1.0.data/data/"
    for expected in ("share/ament_index/resource_index/packages/ps_guidance",
                     "share/ament_index/resource_index/packages/sim_node",
                     "share/ps_guidance/package.xml", "share/sim_node/package.xml",
                     "lib/ps_guidance/guidance_node", "lib/sim_node/sim_node"):
        assert data + expected in names, expected
    entry_points = zipfile.ZipFile(wheel).read("ps_guidance-0.1.0.dist-info/entry_points.txt").decode()
    for script in ("ps-guidance", "guidance_node", "sim_node", "bag_recorder"):
        assert f"{script} =" in entry_points
