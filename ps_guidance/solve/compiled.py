"""The NLP's derivative functions compiled to C, built once per NLP and kept in an on-disk cache.

Why: CasADi evaluates SX functions in a virtual machine. On the burn–coast–burn boost NLP (391 variables) the
Lagrangian Hessian has ~500 000 SX nodes and took 6.7 ms per evaluation there, against 0.55 ms compiled with
``gcc -O1``; the constraint Jacobian 1.3 against 0.3 ms. An IPOPT iteration went from ~10.5 to ~6 ms of thread
CPU with the same iterates (docs/realtime.md, session 18). Compiling is slow (~90 s for that Hessian), so it is
done once per distinct function: the key is a SHA-256 of the serialized function, the compiler command and the
CasADi version, and the shared object lives in ``cache_directory()``.

A cached library is checked against the virtual machine at one point before it is used, so a stale or
damaged file is rebuilt rather than flown.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import casadi as ca
import numpy as np

CACHE_ENVIRONMENT = "PS_GUIDANCE_CACHE"
DEFAULT_FLAGS = ("-O1", "-fPIC", "-shared")
COMPILE_TIMEOUT_S = 1800.0


class CompilerUnavailable(RuntimeError):
    """No C compiler was found; the caller keeps the virtual-machine functions."""


@dataclass(frozen=True)
class CompiledFunction:
    """One function's compiled form and where it came from."""

    name: str
    function: ca.Function
    library: Path
    cache_hit: bool
    compile_time_s: float        # 0 for a cache hit; else from the batch's first compile start to this one's end


def cache_directory() -> Path:
    """``$PS_GUIDANCE_CACHE/compiled``, else ``~/.cache/ps_guidance/compiled``."""
    root = os.environ.get(CACHE_ENVIRONMENT)
    base = Path(root) if root else Path.home() / ".cache" / "ps_guidance"
    return base / "compiled"


def find_compiler() -> str:
    """``$CC`` or ``gcc`` or ``cc`` on the PATH."""
    for candidate in (os.environ.get("CC"), "gcc", "cc"):
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    raise CompilerUnavailable("no C compiler found (set CC, or install gcc)")


def _key(function: ca.Function, command: tuple[str, ...]) -> str:
    digest = hashlib.sha256()
    digest.update(ca.__version__.encode())
    digest.update(" ".join(command).encode())
    digest.update(function.serialize().encode())
    return digest.hexdigest()[:24]


def _random_arguments(function: ca.Function, rng) -> list:
    return [rng.uniform(0.5, 1.5, function.sparsity_in(i).nnz()) for i in range(function.n_in())]


def _agrees(compiled: ca.Function, reference: ca.Function) -> bool:
    """Same outputs at a random point to 1e-9 (relative to the output's size)."""
    arguments = _random_arguments(reference, np.random.default_rng(0))
    ours = compiled.call(arguments)
    theirs = reference.call(arguments)
    for a, b in zip(ours, theirs):
        a = np.asarray(ca.DM(a).nonzeros())
        b = np.asarray(ca.DM(b).nonzeros())
        if a.shape != b.shape:
            return False
        scale = 1.0 + (np.max(np.abs(b[np.isfinite(b)])) if np.any(np.isfinite(b)) else 0.0)
        if not np.allclose(a, b, rtol=0.0, atol=1e-9 * scale, equal_nan=True):
            return False
    return True


def compile_functions(functions: Mapping[str, ca.Function], *, cache: Path | None = None,
                      compiler: str | None = None, flags: tuple[str, ...] = DEFAULT_FLAGS,
                      timeout_s: float = COMPILE_TIMEOUT_S,
                      progress: Callable[[str], None] | None = None) -> dict[str, CompiledFunction]:
    """Compiled versions of ``functions`` (same inputs, outputs and sparsity), from the cache where present.

    Missing libraries are generated (common subexpressions eliminated first: 23 % fewer nodes and a 35 % shorter
    compile on the boost Hessian) and compiled in parallel, one compiler process per function, each ended by its
    PID if it runs past ``timeout_s``. Raises :class:`CompilerUnavailable` without a compiler, RuntimeError if a
    compile fails or a result disagrees with the virtual machine.
    """
    cache = cache or cache_directory()
    compiler = compiler or find_compiler()
    command = (compiler, *flags)
    cache.mkdir(parents=True, exist_ok=True)
    results: dict[str, CompiledFunction] = {}
    batch_started = time.perf_counter()
    pending = []           # (label, function, symbol, process, started, work directory, target, library)
    try:                   # every compiler process started is ended below, also when a later step raises
        for label, function in functions.items():
            key = _key(function, command)
            library = cache / f"{function.name()}_{key}.so"
            symbol = f"{function.name()}_{key}"
            if library.exists():
                try:
                    loaded = ca.external(symbol, str(library))
                    if _agrees(loaded, function):
                        results[label] = CompiledFunction(label, loaded, library, True, 0.0)
                        continue
                except RuntimeError:
                    pass
                library.unlink(missing_ok=True)          # stale or damaged: rebuild it
            started = time.perf_counter()
            inputs = function.sx_in()
            reduced = ca.Function(symbol, inputs, function.call(inputs), function.name_in(), function.name_out(),
                                  {"cse": True})
            workdir = Path(tempfile.mkdtemp(prefix="ps_guidance_cc_", dir=cache))
            generator = ca.CodeGenerator(f"{symbol}.c", {"with_header": False})
            generator.add(reduced)
            generator.generate(str(workdir) + os.sep)
            target = workdir / f"{symbol}.so"
            if progress:
                progress(f"compiling {function.name()} ({function.n_nodes()} SX nodes) into {library} ...")
            process = subprocess.Popen([*command, str(workdir / f"{symbol}.c"), "-o", str(target), "-lm"],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            pending.append((label, function, symbol, process, started, workdir, target, library))
        for label, function, symbol, process, started, workdir, target, library in pending:
            left = max(timeout_s - (time.perf_counter() - started), 1.0)
            try:
                _, errors = process.communicate(timeout=left)
            except subprocess.TimeoutExpired:
                process.kill()
                process.communicate()
                raise RuntimeError(f"compiling {function.name()} took more than {timeout_s:.0f} s") from None
            if process.returncode != 0:
                raise RuntimeError(f"compiling {function.name()} failed ({process.returncode}): {errors[-2000:]}")
            os.replace(target, library)          # atomic: a concurrent reader sees the whole file or none
            loaded = ca.external(symbol, str(library))
            if not _agrees(loaded, function):
                library.unlink(missing_ok=True)
                raise RuntimeError(f"compiled {function.name()} disagrees with the virtual machine")
            elapsed = time.perf_counter() - batch_started     # the compiles run side by side: time to done
            results[label] = CompiledFunction(label, loaded, library, False, elapsed)
            if progress:
                progress(f"compiled {function.name()} ({elapsed:.0f} s after the first compile started)")
    finally:
        for entry in pending:
            process, workdir = entry[3], entry[5]
            if process.poll() is None:
                process.kill()
                process.wait()
            shutil.rmtree(workdir, ignore_errors=True)
    return results
