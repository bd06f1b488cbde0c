"""A solver forced to time out yields FALLBACK commands, not silence (real guidance_node process)."""
from __future__ import annotations

import threading
import time

import numpy as np

from tests.ros.helpers import guidance_argv, running, wait_until


def test_timed_out_re_solves_fly_the_previous_plan_and_say_so(ros_node):
    from ps_guidance_msgs.msg import GuidanceCommand, GuidancePlan, VehicleState

    from ps_guidance.models import REA_SINGLE_STAGE_GUIDANCE as mission, launch_initial_state
    from ps_guidance.ros.conversions import seconds_to_time

    commands, plans, lock = [], [], threading.Lock()
    ros_node.create_subscription(GuidanceCommand, "/guidance/command",
                                 lambda m: (lock.acquire(), commands.append(m), lock.release()), 500)
    ros_node.create_subscription(GuidancePlan, "/guidance/plan",
                                 lambda m: (lock.acquire(), plans.append(m), lock.release()), 50)
    pub = ros_node.create_publisher(VehicleState, "/vehicle/state", 10)
    start = launch_initial_state(mission.launch_site, mission.vehicle.planet)

    def state(seq: int, t: float) -> VehicleState:
        # the nominal lift-off state moved along its initial velocity: close to the plan, never equal
        msg = VehicleState()
        msg.header.stamp, msg.header.frame_id = seconds_to_time(t), "eci"
        msg.sequence, msg.mission_time = seq, t
        r = start.position + start.velocity * t + np.array([0.0, 0.0, 0.5 * 2.0 * t * t])
        msg.position.x, msg.position.y, msg.position.z = (float(v) for v in r)
        msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(v) for v in start.velocity)
        msg.mass = mission.vehicle.initial_mass - 1_500.0 * t
        return msg

    # a 1 ms budget: every warm re-solve hits IPOPT's time limit
    argv = guidance_argv(law="pseudospectral", case="ours-IV", solve_budget_s=0.001, guidance_period_s=1.0,
                         command_rate_hz=20.0, stale_after_s=30.0)
    with running(("guidance", argv)) as (guidance,):
        guidance.wait_for_line("guidance_node up", 300.0)
        assert wait_until(lambda: pub.get_subscription_count() > 0, 30.0)
        time.sleep(0.5)
        for k in range(1, 6):
            pub.publish(state(k, float(k)))
            time.sleep(0.6)
        assert wait_until(lambda: sum(p.status == GuidanceCommand.STATUS_FALLBACK_PREVIOUS_PLAN
                                      for p in list(plans)) >= 3, 60.0), [p.status for p in plans]
        t_quiet = time.monotonic()
        time.sleep(1.0)
    with lock:
        fallback_plans = [p for p in plans if p.status == GuidanceCommand.STATUS_FALLBACK_PREVIOUS_PLAN]
        answered = {c.state_sequence: c for c in commands if c.state_sequence > 0}
        after = [c for c in commands if c.state_sequence == 5]
    assert plans[0].status == GuidanceCommand.STATUS_OK                 # the pre-flight plan
    assert all("Maximum_WallTime" in p.solver_status or "TIME" in p.solver_status.upper()
               or p.iterations <= 3 for p in fallback_plans)
    assert set(range(1, 6)) <= set(answered)                             # every state answered
    fallback_commands = [c for c in commands if c.status == GuidanceCommand.STATUS_FALLBACK_PREVIOUS_PLAN]
    assert fallback_commands, "no FALLBACK_PREVIOUS_PLAN command"
    assert all(c.thrust > 0.0 and "flying plan" in c.status_reason for c in fallback_commands)
    assert len(after) >= 10                       # the heartbeat kept publishing after the last state
