"""One parameter schema per node: declared, validated and documented from here.

Each :class:`ParameterSpec` gives name, type, default, unit, allowed range or
choices, and a one-line description. :func:`declare` declares them on a node
and returns a validated, typed :class:`dict`; :func:`validate` is what the
on-set callback uses to accept or reject a live change with a reason;
:func:`markdown_table` renders the README table.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence


@dataclass(frozen=True)
class ParameterSpec:
    name: str
    type: type
    default: Any
    description: str
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple | None = None
    live: bool = False        # may change while the node runs

    def check(self, value: Any) -> str | None:
        """Reason why ``value`` is not acceptable, or None."""
        if self.type is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, self.type) or (self.type is int and isinstance(value, bool)):
            return f"{self.name}: expected {self.type.__name__}, got {type(value).__name__} {value!r}"
        if self.type is float and value != value:
            return f"{self.name}: NaN is not allowed"
        if self.minimum is not None and value < self.minimum:
            return f"{self.name}: {value} is below the minimum {self.minimum} {self.unit}".rstrip()
        if self.maximum is not None and value > self.maximum:
            return f"{self.name}: {value} is above the maximum {self.maximum} {self.unit}".rstrip()
        if self.choices is not None and value not in self.choices:
            return f"{self.name}: {value!r} is not one of {list(self.choices)}"
        return None


class ParameterError(ValueError):
    """A node parameter has a value the node cannot run with."""


def validate(schema: Sequence[ParameterSpec], values: dict[str, Any]) -> dict[str, Any]:
    """Typed copy of ``values`` (defaults filled in) or :class:`ParameterError` listing every problem."""
    by_name = {spec.name: spec for spec in schema}
    unknown = sorted(set(values) - set(by_name))
    problems = [f"unknown parameter {name!r}" for name in unknown]
    out = {}
    for spec in schema:
        value = values.get(spec.name, spec.default)
        reason = spec.check(value)
        if reason:
            problems.append(reason)
        else:
            out[spec.name] = float(value) if spec.type is float else value
    if problems:
        raise ParameterError("invalid parameters: " + "; ".join(problems))
    return out


def declare(node, schema: Sequence[ParameterSpec]) -> dict[str, Any]:
    """Declare every parameter of ``schema`` on ``node`` and return the validated values."""
    from rcl_interfaces.msg import ParameterDescriptor

    values = {}
    for spec in schema:
        text = f"{spec.description}" + (f" [{spec.unit}]" if spec.unit else "")
        descriptor = ParameterDescriptor(description=text, read_only=not spec.live)
        node.declare_parameter(spec.name, spec.default, descriptor)
        values[spec.name] = node.get_parameter(spec.name).value
    return validate(schema, values)


def yaml_defaults(node_name: str, schema: Sequence[ParameterSpec]) -> str:
    """A ROS 2 parameter file (``--ros-args --params-file FILE``) with every default and its description."""
    import json

    lines = [f"# Parameters of {node_name}, generated from its schema (scripts/update_readme_params.py).",
             f"# Use: {node_name} --ros-args --params-file THIS_FILE", f"{node_name}:", "  ros__parameters:"]
    for spec in schema:
        unit = f" [{spec.unit}]" if spec.unit else ""
        allowed = (f" (one of {', '.join(map(str, spec.choices))})" if spec.choices else "")
        lines.append(f"    # {spec.description}{unit}{allowed}")
        value = json.dumps(spec.default) if not isinstance(spec.default, bool) else str(spec.default).lower()
        lines.append(f"    {spec.name}: {value}")
    return "\n".join(lines) + "\n"


def markdown_table(schema: Sequence[ParameterSpec]) -> str:
    rows = ["| name | type | default | unit | allowed | live | description |",
            "|---|---|---|---|---|---|---|"]
    for s in schema:
        allowed = (", ".join(map(str, s.choices)) if s.choices else
                   f"{'' if s.minimum is None else s.minimum} .. {'' if s.maximum is None else s.maximum}"
                   if (s.minimum is not None or s.maximum is not None) else "")
        rows.append(f"| `{s.name}` | {s.type.__name__} | `{s.default}` | {s.unit} | {allowed} | "
                    f"{'yes' if s.live else 'no'} | {s.description} |")
    return "\n".join(rows)
