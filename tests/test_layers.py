"""Architecture rules that a test can hold in place.

* The numerical core imports no ROS: it must be usable and testable without rclpy.
* sim_node owns the truth dynamics and never imports guidance internals (transcription,
  solver, problems, real-time engine): only physics models, messages and the DDS guard.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE_PACKAGES = ["lgl", "ocp", "transcription", "solve", "problems", "models", "realtime"]
GUIDANCE_INTERNALS = ("ps_guidance.lgl", "ps_guidance.ocp", "ps_guidance.transcription", "ps_guidance.solve",
                      "ps_guidance.problems", "ps_guidance.realtime")


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_numerical_core_imports_no_ros():
    modules = [f"ps_guidance.{p}" for p in CORE_PACKAGES if (ROOT / "ps_guidance" / p).is_dir()]
    for py in sorted((ROOT / "ps_guidance").glob("*/**/*.py")):
        rel = py.relative_to(ROOT).with_suffix("")
        if rel.parts[1] in CORE_PACKAGES:
            modules.append(".".join(p for p in rel.parts if p != "__init__"))
    code = ("import importlib, sys\n"
            f"for m in {sorted(set(modules))!r}: importlib.import_module(m)\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rcl_interfaces', 'ps_guidance_msgs'))\n"
            "print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, f"ROS imported by the core: {out.stdout} {out.stderr[-2000:]}"


def test_core_sources_never_import_ros():
    for package in CORE_PACKAGES:
        for py in (ROOT / "ps_guidance" / package).rglob("*.py"):
            bad = {m for m in _imports(py) if m.split(".")[0] in ("rclpy", "ps_guidance_msgs", "ps_guidance.ros")
                   or m.startswith("ps_guidance.ros")}
            assert not bad, f"{py.relative_to(ROOT)} imports {bad}"


def test_sim_node_does_not_import_guidance_internals():
    for py in (ROOT / "sim_node").rglob("*.py"):
        bad = {m for m in _imports(py) if m.startswith(GUIDANCE_INTERNALS)}
        assert not bad, f"{py.relative_to(ROOT)} imports guidance internals {bad}"
