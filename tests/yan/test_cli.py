from __future__ import annotations

import json

from ps_guidance.commands import yan_cmd


def test_fly_yan_json(capsys):
    import argparse
    parser = argparse.ArgumentParser()
    yan_cmd.register(parser.add_subparsers())
    args = parser.parse_args(["fly-yan", "pendulum-delay-compensated-quiet", "--json"])
    assert args.func(args) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["points"] == 16 and record["initial_force_N"] < -2.9
    assert record["outer_warm_solve_median_s"] > 0 and record["inner_solve_median_s"] > 0
    assert record["pendulum_costate_max_error_N"] < 1e-4
