"""Backend dispatch so one physics formula serves floats, numpy arrays and CasADi symbols.

Every model function in :mod:`ps_guidance.models` is written once, component by component (the way Rea 2001
Ch. 6 writes the equations: R_x, R_y, R_z, ...), using only the handful of elementary functions below. The
backend is chosen from the arguments:

* any CasADi ``SX``/``MX``/``DM`` argument -> :data:`casadi` functions (guidance NLP, symbolic);
* else any ``numpy.ndarray`` argument -> :mod:`numpy` ufuncs (vectorised over nodes or samples);
* else (Python or numpy scalars) -> :mod:`math` (the truth simulator's fast scalar path).

CasADi is imported lazily, only when a CasADi object is actually seen, so the numpy/math path (the truth
simulator) never imports it. The check is by the type's module name so that no import is needed to decide.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np


def _math_if_else(cond, if_true, if_false):
    return if_true if cond else if_false


MATH = SimpleNamespace(
    name="math",
    sqrt=math.sqrt,
    sin=math.sin,
    cos=math.cos,
    tan=math.tan,
    atan2=math.atan2,
    asin=math.asin,
    acos=math.acos,
    exp=math.exp,
    log=math.log,
    fabs=abs,
    fmin=min,
    fmax=max,
    if_else=_math_if_else,
)
"""Scalar backend (Python floats, numpy scalars): the fastest path for a per-step simulator RHS."""

NUMPY = SimpleNamespace(
    name="numpy",
    sqrt=np.sqrt,
    sin=np.sin,
    cos=np.cos,
    tan=np.tan,
    atan2=np.arctan2,
    asin=np.arcsin,
    acos=np.arccos,
    exp=np.exp,
    log=np.log,
    fabs=np.abs,
    fmin=np.minimum,
    fmax=np.maximum,
    if_else=np.where,
)
"""Array backend (elementwise over numpy arrays of equal or broadcastable shape)."""

_CASADI = None


def casadi_ops() -> SimpleNamespace:
    """The CasADi backend (imported on first use)."""
    global _CASADI
    if _CASADI is None:
        import casadi as ca

        _CASADI = SimpleNamespace(
            name="casadi",
            sqrt=ca.sqrt,
            sin=ca.sin,
            cos=ca.cos,
            tan=ca.tan,
            atan2=ca.atan2,
            asin=ca.asin,
            acos=ca.acos,
            exp=ca.exp,
            log=ca.log,
            fabs=ca.fabs,
            fmin=ca.fmin,
            fmax=ca.fmax,
            if_else=ca.if_else,
        )
    return _CASADI


def ops_for(*values) -> SimpleNamespace:
    """Pick the backend for a set of arguments (CasADi > numpy array > math scalar)."""
    found_array = False
    for value in values:
        module = type(value).__module__
        if module.startswith("casadi"):
            return casadi_ops()
        if isinstance(value, np.ndarray):
            found_array = True
    return NUMPY if found_array else MATH
