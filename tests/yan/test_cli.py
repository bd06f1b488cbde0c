from __future__ import annotations

import json

from ps_guidance import cli
from ps_guidance.commands import fly_cmd, yan_cmd


def test_fly_flies_a_yan_scenario_with_its_own_json_figures(capsys):
    args = cli.build_parser().parse_args(["fly", "pendulum-delay-compensated-quiet", "--json"])
    assert args.func(args) == 0
    out = capsys.readouterr()
    record = json.loads(out.out)
    assert record["points"] == 16 and record["initial_force_N"] < -2.9
    assert record["outer_warm_solve_median_s"] > 0 and record["inner_solve_median_s"] > 0
    assert record["pendulum_costate_max_error_N"] < 1e-4
    assert "deprecated" not in out.err


def test_fly_yan_is_a_deprecated_alias_of_fly(capsys, monkeypatch):
    calls = []
    monkeypatch.setattr(yan_cmd, "scenario_figures", lambda name, seed, samples: calls.append((name, seed, samples))
                        or {"name": name})
    args = cli.build_parser().parse_args(["fly-yan", "magnetic-case2", "--json", "--samples", "7"])
    assert args.func(args) == 0
    out = capsys.readouterr()
    assert "deprecated" in out.err and "ps-guidance fly magnetic-case2" in out.err
    assert json.loads(out.out) == {"name": "magnetic-case2"} and calls == [("magnetic-case2", 0, 7)]


def test_fly_help_lists_every_launch_case_and_yan_scenario(capsys):
    from ps_guidance.flight.cases import CASES, DISPERSED

    assert set(fly_cmd.LAUNCH_CASES) == set(CASES) | set(DISPERSED)
    parser = cli.build_parser()
    try:
        parser.parse_args(["fly", "--help"])
    except SystemExit:
        pass
    listed = capsys.readouterr().out
    for name in (*fly_cmd.LAUNCH_CASES, *yan_cmd.NAMES):
        assert f"  {name} " in listed
    args = parser.parse_args(["fly", "no-such-flight"])
    assert args.func(args) == 2
    assert "unknown flight 'no-such-flight'" in capsys.readouterr().err
