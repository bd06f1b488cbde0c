"""Problems of Yan (2006), *Dynamics and Real-Time Optimal Control of Satellite Attitude and Satellite
Formation Systems*, Ch. II–III (issue 7; docs/yan.md). :data:`YAN_ENTRIES` is merged into the main registry.

* ``yan_pendulum`` — inverted pendulum on a cart, one 10-s receding window (32 LGL points);
* ``yan_npsat1_slew`` — NPSAT1 time-optimal 180° magnetic slew, t0 and tf free (32 points);
* ``yan_magnetic_lq`` — LQ magnetic stabilisation over one orbit (30 points), the NLP twin of the PS law.
"""
from __future__ import annotations

from ps_guidance.problems import ProblemEntry

_P = "ps_guidance.problems.yan."

YAN_ENTRIES: tuple = (
    ProblemEntry("yan_pendulum", _P + "pendulum", 32),
    ProblemEntry("yan_npsat1_slew", _P + "npsat1_slew", 32),
    ProblemEntry("yan_magnetic_lq", _P + "magnetic_stabilization", 30),
)

__all__ = ["YAN_ENTRIES"]
