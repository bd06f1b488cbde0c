"""guidance_node's EngineLaw against the simulator's zero-order hold: powered commands are sampled at the middle
of the interval they will be held over, and in the terminal phase every state refreshes the cutoff."""
from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from ps_guidance.realtime.types import IDENTITY_QUATERNION, Command, CommandStatus, MeasuredState
from ps_guidance.ros.guidance_node import EngineLaw


class RampEngine:
    """Thrust 1000 t N until ``cutoff`` (then CUTOFF), COAST on [coast_start, coast_end)."""

    def __init__(self, cutoff=math.inf, coast=(math.inf, math.inf)):
        self.cutoff, self.coast = cutoff, coast
        self.current_plan = SimpleNamespace(snapshot=SimpleNamespace(times=np.array([0.0])),
                                            cutoff_time=None if math.isinf(cutoff) else cutoff,
                                            coasts=[SimpleNamespace(start=coast[0], end=coast[1])])
        self.refreshed = []

    def refresh_cutoff(self, state):
        self.refreshed.append(state.time)

    def command_at(self, t):
        status, thrust = CommandStatus.OK, 1000.0 * t
        if t >= self.cutoff:
            status, thrust = CommandStatus.CUTOFF, 0.0
        elif self.coast[0] <= t < self.coast[1]:
            status, thrust = CommandStatus.COAST, 0.0
        return Command(time=t, status=status, thrust=thrust, thrust_direction=np.array([1.0, 0.0, 0.0]),
                       attitude=IDENTITY_QUATERNION)


def state(t, sequence=0):
    return MeasuredState(time=t, position=[7e6, 0, 0], velocity=[0, 7e3, 0], mass=1e4, sequence=sequence)


def test_powered_commands_are_sampled_at_the_middle_of_the_hold():
    law = EngineLaw(RampEngine())
    first = law.command(state(1.0))
    assert first.thrust == pytest.approx(1000.0)                # no spacing known yet: the state's time
    second = law.command(state(1.1, 1))
    assert second.thrust == pytest.approx(1150.0)               # the mean of the ramp over [1.1, 1.2]
    assert second.time == pytest.approx(1.1) and second.plan_age == pytest.approx(1.1)
    assert law.command(state(1.1, 1)).thrust == pytest.approx(1150.0)   # the same state again (lockstep)
    assert law.engine.refreshed == [1.0, 1.1, 1.1]
    assert EngineLaw(RampEngine(), hold_midpoint=False).command(state(1.0)).thrust == pytest.approx(1000.0)


def test_the_hold_ends_at_a_cutoff_or_engine_off_inside_it():
    law = EngineLaw(RampEngine(cutoff=2.23))
    law.command(state(2.1))
    held = law.command(state(2.2, 1))
    assert held.thrust == pytest.approx(1000.0 * 2.215)         # the middle of [2.2, 2.23]
    assert held.cutoff_time == pytest.approx(2.23)
    law = EngineLaw(RampEngine(coast=(3.26, 9.0)))
    law.command(state(3.1))
    held = law.command(state(3.2, 1))
    assert held.thrust == pytest.approx(1000.0 * 3.23) and held.engine_off_time == pytest.approx(3.26)
    coasting = law.command(state(3.3, 2))
    assert coasting.status == CommandStatus.COAST and coasting.thrust == 0.0


def test_a_gap_longer_than_a_hold_is_not_taken_for_one():
    law = EngineLaw(RampEngine())
    law.command(state(1.0))
    assert law.command(state(5.0, 1)).thrust == pytest.approx(5000.0)   # a dropped stream: sample at t
