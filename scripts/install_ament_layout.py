"""Install the ROS 2 package layout of pyproject.toml's data-files into a prefix.

A regular (non-editable) ``pip install .`` puts ``[tool.setuptools.data-files]``
under the environment prefix by itself. Editable installs (PEP 660), which the
development set-up uses so that source edits take effect at once, skip data
files; this script copies the very same table into the prefix so that
``ament_index_python`` and ``ros2 run`` find ``ps_guidance`` and ``sim_node``.

Usage: python scripts/install_ament_layout.py [PREFIX]   (default: sys.prefix)
"""
from __future__ import annotations

import shutil
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    prefix = Path(argv[1]) if len(argv) > 1 else Path(sys.prefix)
    table = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["data-files"]
    for destination, sources in table.items():
        target_dir = prefix / destination
        target_dir.mkdir(parents=True, exist_ok=True)
        for source in sources:
            src = ROOT / source
            dst = target_dir / src.name
            shutil.copy2(src, dst)  # copy2 keeps the executable bit of lib/<pkg>/<exe>
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
