"""Compiled derivative functions (``solve/compiled.py``): the same NLP solved with the same iterates, a second
build served from the cache, a damaged cache file rebuilt, and no compiler a warning rather than a failure."""
import os
from dataclasses import replace
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ps_guidance.problems import goddard_cops
from ps_guidance.solve import Solver, SolverOptions
from ps_guidance.solve import compiled
from ps_guidance.transcription import transcribe

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                                reason="no C compiler")


ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENVIRONMENT, str(tmp_path))
    return tmp_path / "compiled"


def _goddard(compiled_derivatives: bool) -> Solver:
    return Solver(transcribe(goddard_cops.setup(), points=12),
                  SolverOptions(compiled_derivatives=compiled_derivatives))


def test_compiled_derivatives_give_the_virtual_machines_iterates(cache):
    reference = _goddard(False)
    fast = _goddard(True)
    assert reference.derivatives == "virtual machine" and fast.derivatives == "compiled"
    assert fast.compile_time_s > 0.0 and len(list(cache.glob("*.so"))) == 4      # H, J, grad f and (f, g)
    cold_vm, cold_c = reference.solve(), fast.solve()
    assert cold_c.success and cold_c.iterations == cold_vm.iterations
    assert cold_c.objective == pytest.approx(cold_vm.objective, rel=1e-10)
    # and the warm instance (it shares the compiled functions)
    warm_vm, warm_c = reference.solve(cold_vm), fast.solve(cold_c)
    assert warm_c.warm_started and warm_c.iterations == warm_vm.iterations
    assert warm_c.objective == pytest.approx(warm_vm.objective, rel=1e-10)
    # the warm instance evaluates the compiled f and g (no virtual machine left in its iterations)
    assert [f.class_name() for f in fast._warm.get_function("nlp_g").find_functions()] == ["External"]
    assert float(fast._g_function(warm_c.nlp.x, fast.parameter_values)[0]) == pytest.approx(
        float(reference._g_function(warm_vm.nlp.x, reference.parameter_values)[0]), abs=1e-9)


def test_another_process_loads_the_cache_and_a_damaged_file_is_rebuilt(cache, capsys):
    # another process compiles; this one has loaded nothing yet (a loaded library must not be overwritten)
    build = ("from tests.core.test_compiled_derivatives import _goddard; s = _goddard(True); "
             "assert s.derivatives == 'compiled' and s.compile_time_s > 0")
    subprocess.run([sys.executable, "-c", build], check=True, timeout=600, cwd=ROOT, env=os.environ.copy())
    libraries = sorted(cache.glob("*.so"))
    assert len(libraries) == 4
    hessian = next(path for path in libraries if path.name.startswith("nlp_hess_l"))
    hessian.write_bytes(b"not a shared object")
    rebuilt = _goddard(True)
    assert rebuilt.derivatives == "compiled" and 0.0 < rebuilt.compile_time_s
    assert sorted(rebuilt.compiled_libraries.values()) == sorted(map(str, libraries))
    assert rebuilt.solve().success
    output = capsys.readouterr().out
    assert "compiling nlp_hess_l" in output and "compiling nlp_jac_g" not in output     # the others were hits


def test_without_a_compiler_the_solver_warns_and_keeps_the_virtual_machine(cache, monkeypatch):
    monkeypatch.setenv("CC", "")
    monkeypatch.setattr(compiled.shutil, "which", lambda name: None)
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        solver = _goddard(True)
    assert solver.derivatives == "virtual machine" and solver.solve().success


def test_a_failing_compiler_leaves_the_virtual_machine_and_says_why(cache, monkeypatch):
    monkeypatch.setenv("CC", shutil.which("false") or "/bin/false")
    with pytest.warns(RuntimeWarning, match="compiling nlp_.* failed"):
        solver = _goddard(True)
    assert solver.derivatives == "virtual machine" and solver.solve().success
    assert not list(cache.glob("*.so"))


def test_a_coast_guidance_flight_is_the_same_with_compiled_derivatives():
    """ours-IV-coast untimed (deterministic) for its first 12 s: the same re-plans, iterate for iterate. Uses the
    user cache (``~/.cache/ps_guidance``): on a fresh machine the boost NLP compiles here once (~2 min)."""
    import numpy as np

    from ps_guidance.flight import case_named, fly
    from ps_guidance.flight.cases import with_derivatives

    case = replace(case_named("ours-IV-coast"), wall_budget_s=None)
    assert case.guidance.compiled_derivatives                         # the shipped coast guidance compiles
    runs = {mode: fly(with_derivatives(case, mode), stop_time=12.0) for mode in ("compiled", "virtual-machine")}
    solvers = {mode: run.engine.problem.solvers["boost"] for mode, run in runs.items()}
    assert solvers["compiled"].derivatives == "compiled" and solvers["virtual-machine"].derivatives == "virtual machine"
    records = {mode: [r for r in run.engine.records if r.solved] for mode, run in runs.items()}
    assert len(records["compiled"]) == len(records["virtual-machine"]) >= 10
    for a, b in zip(records["compiled"], records["virtual-machine"]):
        assert a.iterations == b.iterations and a.status == b.status
    assert np.allclose(runs["compiled"].states[-1], runs["virtual-machine"].states[-1], rtol=1e-9, atol=1e-6)
