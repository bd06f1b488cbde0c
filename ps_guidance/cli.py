"""The ``ps-guidance`` command line.

Each verb lives in its own module under :mod:`ps_guidance.commands`; a module
exposes ``register(subparsers)`` which adds its sub-parser(s) and sets
``func`` (called with the parsed namespace, returns an exit code).
Modules are imported lazily by name so that ``ps-guidance --help`` stays fast
and a verb that needs ROS does not make the numerical verbs import rclpy.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# Order here is the order shown by --help.
COMMAND_MODULES = (
    "ps_guidance.commands.solve_cmd",   # problems, solve
    "ps_guidance.commands.report_cmd",  # report: solve + between-node check + Rea-style plots
    "ps_guidance.commands.fly_cmd",     # fly: offline flights (Rea's Cases, ours; Yan's pendulum, slew, magnetic law)
    "ps_guidance.commands.yan_cmd",     # fly-yan: deprecated alias of `fly NAME` for Yan's scenarios
    "ps_guidance.commands.demo_cmd",    # demo over DDS, bag-info, bag-repair, ros-run stand-in
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ps-guidance",
        description="Real-time Legendre pseudospectral guidance (LGL, CasADi + IPOPT) and its ROS 2 stack.",
    )
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            continue  # a verb module not written yet must not break the others
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
