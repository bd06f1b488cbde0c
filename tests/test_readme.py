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


def test_default_parameter_files_are_current_and_valid():
    import yaml

    from ps_guidance.ros.guidance_node import GUIDANCE_PARAMETERS
    from ps_guidance.ros.parameters import validate, yaml_defaults
    from sim_node.node import SIM_PARAMETERS

    for name, schema in (("guidance_node", GUIDANCE_PARAMETERS), ("sim_node", SIM_PARAMETERS)):
        path = README.parent / "config" / f"{name}.yaml"
        assert path.read_text() == yaml_defaults(name, schema)
        values = yaml.safe_load(path.read_text())[name]["ros__parameters"]
        assert validate(schema, values) == {s.name: s.default for s in schema}


def test_readme_example_runs_and_reaches_the_published_goddard_optimum(capsys):
    """The README's example is real code: COPS Goddard h(tf) = 1.01283 (Dolan, More & Munson 2004)."""
    text = README.read_text()
    block = re.search(r"Defining and solving a problem.*?```python\n(.*?)```", text, re.S).group(1)
    namespace: dict = {}
    exec(compile(block, "README example", "exec"), namespace)
    solution = namespace["solution"]
    assert solution.success
    assert abs(solution.objective - 1.01283) < 1e-4
    assert "SOLVED" in capsys.readouterr().out
