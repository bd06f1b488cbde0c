"""The README's parameter tables are generated from the nodes' schemas: they cannot drift."""
from __future__ import annotations

import re
from pathlib import Path

from ps_guidance.ros.parameters import markdown_table

README = Path(__file__).resolve().parents[1] / "README.md"


def _block(name: str) -> str:
    match = re.search(rf"<!-- params:{name} -->\n(.*?)\n<!-- /params -->", README.read_text(), re.S)
    assert match, f"README has no parameter block for {name}"
    return match.group(1).strip()


def test_guidance_node_parameter_table_is_current():
    from ps_guidance.ros.guidance_node import GUIDANCE_PARAMETERS

    assert _block("guidance_node") == markdown_table(GUIDANCE_PARAMETERS)


def test_sim_node_parameter_table_is_current():
    from sim_node.node import SIM_PARAMETERS

    assert _block("sim_node") == markdown_table(SIM_PARAMETERS)


def test_readme_names_the_two_commands_and_ci_calls_the_test_command():
    text = README.read_text()
    assert "./run demo" in text and "./run test" in text
    ci = (README.parent / ".ci" / "run").read_text()
    assert "./run test" in ci
