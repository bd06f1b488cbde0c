"""App. E cubic, the 2-D/3-D guess plumbing and the ``report`` verb."""
import argparse
import json

import numpy as np
import pytest

from ps_guidance.problems.rea import REA_ENTRIES
from ps_guidance.problems.rea.guess import cubic


def test_cubic_matches_end_conditions():
    y, yd, ydd = cubic(np.array([0.0, 7.0]), 7.0, 1.0, 2.0, -3.0, 0.5)
    assert y == pytest.approx([1.0, -3.0]) and yd == pytest.approx([2.0, 0.5])


def test_entries_load():
    names = [e.name for e in REA_ENTRIES]
    assert len(set(names)) == len(names)
    for entry in REA_ENTRIES:
        problem = entry.setup()
        assert problem.phases and entry.description


def test_report_command(tmp_path, capsys):
    from ps_guidance.commands import report_cmd
    parser = argparse.ArgumentParser()
    report_cmd.register(parser.add_subparsers())
    args = parser.parse_args(["report", "rea_goddard_single_stage", "--nodes", "30", "--out", str(tmp_path), "--json"])
    assert args.func(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["success"] and report["check"]["family"] == "goddard"
    assert len(report["plots"]) == 7 and all((tmp_path / p.split("/")[-1]).exists() for p in report["plots"])
