"""Input guarding and command bookkeeping around a guidance law, without ROS.

A :class:`GuidanceSession` receives states (``on_state``) and clock ticks
(``on_tick``) and always answers with a :class:`Command`:

* a valid, in-order state in the expected frame is accepted and handed to the
  law; its command is returned (status from the law: OK, COAST, CUTOFF, ...);
* a state with NaN/Inf, a wrong frame id, or a stamp not after the last
  accepted one is rejected, counted by reason, and answered with
  INVALID_STATE: the last good command is repeated (or a zero-thrust one
  when there is none);
* a tick with no state for longer than ``stale_after_s`` gives STALE_STATE,
  and before the first state WAITING.

Once a law has said CUTOFF the session keeps answering CUTOFF: guidance is
finished and a late state must not relight the engine.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from .types import IDENTITY_QUATERNION, Command, CommandStatus, MeasuredState


class GuidanceLaw(Protocol):
    def command(self, state: MeasuredState) -> Command: ...


@dataclass
class GuidanceSession:
    law: GuidanceLaw
    frame_id: str = "eci"
    stale_after_s: float = 1.0
    last_state: MeasuredState | None = None
    last_command: Command | None = None
    last_state_clock: float | None = None      # clock reading when last_state arrived
    latest_sequence: int = 0                   # latest sequence received, valid or not
    rejected: Counter = field(default_factory=Counter)
    finished: bool = False

    def _reject(self, state: MeasuredState, reason: str) -> Command:
        key = reason.split(":")[0]
        self.rejected[key] += 1
        base = self.last_command or self._idle_command(state.time if math.isfinite(state.time) else 0.0)
        return replace(base, status=CommandStatus.INVALID_STATE, reason=f"state rejected: {reason}",
                       state_sequence=state.sequence)

    def _idle_command(self, time: float, status: CommandStatus = CommandStatus.WAITING,
                      reason: str = "no state received yet") -> Command:
        return Command(time=time, status=status, thrust=0.0, thrust_direction=np.array([1.0, 0.0, 0.0]),
                       attitude=IDENTITY_QUATERNION, reason=reason, state_sequence=self.latest_sequence)

    def on_state(self, state: MeasuredState, clock_s: float) -> Command:
        self.latest_sequence = max(self.latest_sequence, state.sequence)
        reason = state.invalid_reason()
        if reason is None and state.frame_id != self.frame_id:
            reason = f"wrong frame: {state.frame_id!r}, expected {self.frame_id!r}"
        if (reason is None and self.last_state is not None and self.last_command is not None
                and state.sequence == self.last_state.sequence and state.time == self.last_state.time):
            # the same state again (a publisher re-sending the state it waits on, e.g. the real-time sim's
            # start-up handshake): not news, and not out of order; answered with the command already given
            self.last_state_clock = clock_s
            return self.last_command
        if reason is None and self.last_state is not None and state.time <= self.last_state.time:
            reason = (f"out of order: time {state.time:.6f} s not after the last accepted "
                      f"{self.last_state.time:.6f} s")
        if reason is not None:
            return self._reject(state, reason)
        self.last_state, self.last_state_clock = state, clock_s
        if self.finished:
            command = replace(self.last_command, time=state.time, state_sequence=state.sequence)
        else:
            command = self.law.command(state)
            self.finished = command.status == CommandStatus.CUTOFF
        self.last_command = command
        return command

    def on_tick(self, clock_s: float) -> Command:
        if self.last_state is None or self.last_command is None:
            return self._idle_command(0.0)
        age = clock_s - self.last_state_clock
        command = replace(self.last_command, state_age=age, state_sequence=self.latest_sequence)
        if age > self.stale_after_s and not self.finished:
            command = replace(command, status=CommandStatus.STALE_STATE,
                              reason=f"no valid state for {age:.2f} s (limit {self.stale_after_s:.2f} s)")
        return command
