"""Start ROS nodes as real processes on loopback DDS, and end them by PID.

Used by the demo runner and the integration tests. Every wait is bounded;
:meth:`ManagedProcess.stop` escalates SIGINT -> SIGTERM -> SIGKILL on the
child's own PID (never a process group or name match), so nothing outlives
the run. A child started here also ends when its parent dies without
stopping it (a runner SIGKILLed by a test's timeout, say): the child's entry
point calls :func:`end_with_parent`, which asks the kernel for SIGTERM on
the parent's death (Linux ``PR_SET_PDEATHSIG``).
"""
from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Callable

from ps_guidance.ros.dds_guard import loopback_environment, loopback_problems

PARENT_PID_VARIABLE = "PS_GUIDANCE_PARENT_PID"
_PR_SET_PDEATHSIG = 1


def end_with_parent(environ: dict[str, str] | None = None) -> bool:
    """If started (directly or not) by a :class:`ManagedProcess`, receive SIGTERM when the parent dies.

    Called first thing by every node entry point. The request is made by the
    child itself (not in a ``preexec_fn``, which is unsafe in a threaded
    parent) and binds it to its direct parent: for a node started through a
    launcher (``ps-guidance ros-run``) that is the launcher, whose own death
    then ends the node. If the managing process is already gone, exit at
    once. Returns whether the binding is active (False outside Linux or when
    not managed).
    """
    env = os.environ if environ is None else environ
    text = env.get(PARENT_PID_VARIABLE)
    if not text or not sys.platform.startswith("linux"):
        return False
    try:
        parent_pid = int(text)
    except ValueError:
        return False
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
        return False
    if not _alive(parent_pid):          # it died before the request was made
        raise SystemExit(f"managing process {parent_pid} is gone; not starting")
    return True


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def private_domain_id(seed: int | None = None) -> int:
    """A domain id in 10..99 derived from ``seed`` (default: this PID), to keep runs apart."""
    return 10 + (os.getpid() if seed is None else seed) % 90


class ManagedProcess:
    """A child process whose output lines are collected (and optionally echoed)."""

    def __init__(self, name: str, argv: list[str], env: dict[str, str], log_path: Path | None = None,
                 echo: Callable[[str], None] | None = None, cwd: str | None = None):
        problems = loopback_problems(env)
        if problems:
            raise RuntimeError(f"refusing to start {name}: " + "; ".join(problems))
        self.name = name
        self.argv = argv
        self.lines: "queue.Queue[str]" = queue.Queue()
        self.all_lines: list[str] = []
        self._echo = echo
        self._log = open(log_path, "w") if log_path else None
        env = {**env, PARENT_PID_VARIABLE: str(os.getpid())}
        self.proc = subprocess.Popen(argv, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, text=True, bufsize=1)
        self.pid = self.proc.pid
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            line = line.rstrip("\n")
            self.all_lines.append(line)
            self.lines.put(line)
            if self._log:
                self._log.write(line + "\n")
                self._log.flush()
            if self._echo:
                self._echo(f"[{self.name}] {line}")

    def wait_for_line(self, prefix: str, timeout_s: float) -> str:
        """First output line starting with ``prefix`` (or containing it); TimeoutError after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError(f"{self.name}: no line {prefix!r} within {timeout_s} s")
            try:
                line = self.lines.get(timeout=min(remaining, 0.2))
            except queue.Empty:
                if self.proc.poll() is not None and self.lines.empty():
                    raise RuntimeError(f"{self.name} exited with {self.proc.returncode} before printing {prefix!r}; "
                                       f"last output: {self.all_lines[-10:]}")
                continue
            if line.startswith(prefix) or prefix in line:
                return line

    def wait(self, timeout_s: float) -> int | None:
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, grace_s: float = 5.0) -> int:
        """End the child by its PID: SIGINT, then SIGTERM, then SIGKILL; returns its exit code."""
        for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 2.0), (signal.SIGKILL, 5.0)):
            if self.proc.poll() is not None:
                break
            try:
                os.kill(self.pid, sig)
            except ProcessLookupError:
                break
            if self.wait(wait_s) is not None:
                break
        self._reader.join(timeout=2.0)
        if self._log:
            self._log.close()
            self._log = None
        return self.proc.returncode

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.kill(self.pid, signal.SIGKILL)
            self.proc.wait(timeout=5.0)


def python_module_argv(module: str, *args: str) -> list[str]:
    return [sys.executable, "-m", module, *args]


def ros_args(parameters: dict[str, object]) -> list[str]:
    """``--ros-args -p name:=value ...`` for a parameter dict (YAML-compatible literals)."""
    out = ["--ros-args"]
    for name, value in parameters.items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, float):
            text = repr(value)
        else:
            text = str(value)
        out += ["-p", f"{name}:={text}"]
    return out


__all__ = ["ManagedProcess", "end_with_parent", "loopback_environment", "private_domain_id", "python_module_argv",
           "ros_args"]
