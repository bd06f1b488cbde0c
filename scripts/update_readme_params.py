"""Regenerate, from the nodes' schemas, the parameter tables in README.md and the default parameter files
config/guidance_node.yaml and config/sim_node.yaml (tests/test_readme.py checks both)."""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ps_guidance.ros.guidance_node import GUIDANCE_PARAMETERS  # noqa: E402
from ps_guidance.ros.parameters import markdown_table, yaml_defaults  # noqa: E402
from sim_node.node import SIM_PARAMETERS  # noqa: E402

readme = ROOT / "README.md"
text = readme.read_text()
for name, schema in (("guidance_node", GUIDANCE_PARAMETERS), ("sim_node", SIM_PARAMETERS)):
    text = re.sub(rf"(<!-- params:{name} -->\n).*?(\n<!-- /params -->)",
                  lambda m, s=schema: m.group(1) + markdown_table(s) + m.group(2), text, flags=re.S)
readme.write_text(text)

(ROOT / "config").mkdir(exist_ok=True)
for name, schema in (("guidance_node", GUIDANCE_PARAMETERS), ("sim_node", SIM_PARAMETERS)):
    (ROOT / "config" / f"{name}.yaml").write_text(yaml_defaults(name, schema))
