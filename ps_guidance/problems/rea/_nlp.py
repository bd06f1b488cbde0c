"""NLP-level additions to a transcribed problem (legacy path, see docs/rea_problems.md, "core gaps").

**The problems of this package no longer use it**: node-1 controls are ``Phase.add_control(..., initial=...)``
and mass monotonicity is ``Phase.add_monotonic_constraint`` in the core. :class:`NlpExtras` /
:func:`apply_extras` stay (unchanged behaviour) for callers that transcribe their own problems, e.g.
``ps_guidance.realtime.ascent_guidance``. Originally:

Two things Rea's launch problems need that a :class:`~ps_guidance.ocp.Problem` cannot declare:

* **node-1 controls fixed by bounds** (Rea Chs. 4–6: "the initial states *and controls* are fixed by
  equal bounds at node 1"; eq. 6.51): the core has per-node bounds for states only;
* **cross-node constraints**, here Rea's mass-change constraint (eq. 6.26)
  ``m_{i+1} - m_i <= 0, i = 1 … n - 1``: a path constraint sees one node at a time.

Both are applied to a :class:`~ps_guidance.transcription.TranscribedProblem` *before* the
:class:`~ps_guidance.solve.Solver` is built: extra variable bounds (lbx = ubx) and extra rows of g
(kind 2, "other"), so nothing in the solver, warm start or solution extraction changes. The added rows
are written in the NLP's scaled variables (the state's own scale), i.e. they are O(1).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from ps_guidance.solve import Solver, SolverOptions, WarmStartOptions
from ps_guidance.transcription import Mesh, TranscribedProblem, TranscriptionOptions, transcribe


@dataclass(frozen=True)
class NlpExtras:
    """What to add to a transcribed problem.

    initial_controls : phase -> {control: value} fixed at the phase's first control node.
    monotone_decreasing : (phase, state) pairs with x_{i+1} - x_i <= 0 between consecutive nodes.
    """

    initial_controls: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    monotone_decreasing: Sequence[tuple[str, str]] = ()


def apply_extras(tp: TranscribedProblem, extras: NlpExtras) -> TranscribedProblem:
    """Add ``extras`` to ``tp`` in place (before a Solver is built) and return it."""
    for phase, values in extras.initial_controls.items():
        layout = tp.layouts[phase]
        for name, value in values.items():
            j = layout.control_names.index(name)
            index = int(layout.control_index[0, j])
            scaled = (float(value) - layout.control_shift[j]) / layout.control_scale[j]
            tp.lbx[index] = tp.ubx[index] = tp.x0[index] = scaled
    rows = []
    for phase, name in extras.monotone_decreasing:
        layout = tp.layouts[phase]
        columns = layout.state_index[:, layout.state_names.index(name)]
        if np.any(columns < 0):
            raise ValueError(f"{phase}.{name}: a D² velocity cannot carry a monotonicity constraint")
        w = tp.nlp["x"]
        rows.append(ca.vertcat(*[w[int(columns[i + 1])] - w[int(columns[i])] for i in range(columns.size - 1)]))
    if rows:
        extra = ca.vertcat(*rows)
        n = extra.numel()
        tp.nlp = dict(tp.nlp, g=ca.vertcat(tp.nlp["g"], extra))
        tp.lbg = np.concatenate([tp.lbg, np.full(n, -np.inf)])
        tp.ubg = np.concatenate([tp.ubg, np.zeros(n)])
        tp.row_kinds = np.concatenate([tp.row_kinds, np.full(n, 2)])
    return tp


def build_solver(problem, mesh: Mesh, options: TranscriptionOptions, extras: NlpExtras | None = None,
                 solver_options: SolverOptions | None = None,
                 warm_options: WarmStartOptions | None = None) -> Solver:
    """transcribe → apply extras → Solver (built once)."""
    tp = transcribe(problem, mesh, options)
    if extras is not None:
        apply_extras(tp, extras)
    return Solver(tp, solver_options, warm_options)
