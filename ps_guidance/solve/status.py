"""Named solver outcomes, mapped from IPOPT's return_status strings."""
from __future__ import annotations

from enum import Enum


class SolveStatus(str, Enum):
    """Outcome of one NLP solve. ``str`` valued so it serialises as its name."""

    SOLVED = "SOLVED"              # IPOPT Solve_Succeeded: tol met
    ACCEPTABLE = "ACCEPTABLE"      # Solved_To_Acceptable_Level: acceptable_tol met for acceptable_iter iterations
    MAX_ITER = "MAX_ITER"          # iteration limit (IPOPT's or the per-solve one)
    TIME_LIMIT = "TIME_LIMIT"      # wall-time limit (per-solve) or IPOPT's own time limits
    FEASIBLE = "FEASIBLE"          # stopped at the per-solve soft deadline on a primal-feasible iterate (not optimal)
    NEAR_FEASIBLE = "NEAR_FEASIBLE"  # stopped at the hard limit on an iterate within a looser tolerance, accepted
    #                                  as flyable by the real-time engine (EngineConfig.deadline_feasibility_tol)
    INFEASIBLE = "INFEASIBLE"      # local infeasibility detected (the constraints cannot be met)
    FAILED = "FAILED"              # anything else: restoration failure, NaN/Inf, tiny steps, …

    @property
    def success(self) -> bool:
        """A usable optimum: SOLVED or ACCEPTABLE."""
        return self in (SolveStatus.SOLVED, SolveStatus.ACCEPTABLE)

    @property
    def usable(self) -> bool:
        """A plan that satisfies the constraints: an optimum, a feasible iterate stopped at the soft
        deadline, or a near-feasible one accepted at the hard limit (real-time guidance flies it rather than a
        stale plan)."""
        return self.success or self in (SolveStatus.FEASIBLE, SolveStatus.NEAR_FEASIBLE)


_IPOPT_STATUS = {
    "Solve_Succeeded": SolveStatus.SOLVED,
    "Solved_To_Acceptable_Level": SolveStatus.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": SolveStatus.MAX_ITER,
    "Maximum_WallTime_Exceeded": SolveStatus.TIME_LIMIT,
    "Maximum_CpuTime_Exceeded": SolveStatus.TIME_LIMIT,
    "Infeasible_Problem_Detected": SolveStatus.INFEASIBLE,
}


def status_from_ipopt(return_status: str, stop_reason: SolveStatus | None = None) -> SolveStatus:
    """Map IPOPT's ``return_status``. ``User_Requested_Stop`` comes from our own per-solve limits,
    whose reason the iteration callback records in ``stop_reason``."""
    if return_status == "User_Requested_Stop" and stop_reason is not None:
        return stop_reason
    return _IPOPT_STATUS.get(return_status, SolveStatus.FAILED)
