"""sim_node: integrates a truth model and closes the loop with guidance over DDS.

Publishes ``/vehicle/state`` (ps_guidance_msgs/VehicleState) once per
``cycle_s`` of simulated time and ``/clock`` (rosgraph_msgs/Clock) so nodes
with ``use_sim_time`` follow simulated time. Applies the latest
``/guidance/command`` (the scenario's control from it: thrust and attitude for
the launch, ``cart_force[N]`` for ``yan_pendulum``, ``dipole_x/y/z[A*m^2]`` for
``yan_npsat1_slew`` and ``yan_magnetic``) with a zero-order hold over the cycle
(after ``actuation_delay_s``, during which the previous command still acts) and
integrates with fixed RK4 steps of ``step_s``. Orbit scenarios start at their
epoch (``start_time_s``: the slew's orbit time) and carry attitude, body rates
and position/velocity on the orbit in the state.

Time modes:

* ``lockstep`` (default; deterministic): after publishing state k the
  simulation waits (at most ``command_timeout_s`` of wall time) for a command
  whose ``state_sequence`` is k, then advances. A timeout is counted and the
  previous command is held.
* ``realtime``: simulated time advances at ``speed`` times wall time whatever
  guidance does; its latency then matters, as in flight.

At the end (scenario end condition, or a CUTOFF command) the run summary is
printed as one JSON line (prefix ``SIM_SUMMARY``) and published on
``/sim/summary`` (std_msgs/String, transient local).
"""
from __future__ import annotations

import json
import math
import sys
import threading
import time

import numpy as np

from ps_guidance.ros.dds_guard import require_loopback
from ps_guidance.ros.processes import end_with_parent
from ps_guidance.ros.parameters import ParameterError, ParameterSpec
from sim_node.scenarios import SCENARIOS, rk4_step

SIM_PARAMETERS = (
    ParameterSpec("scenario", str, "vertical_ascent", "truth model to integrate", choices=tuple(SCENARIOS)),
    ParameterSpec("mode", str, "lockstep", "time mode", choices=("lockstep", "realtime")),
    ParameterSpec("speed", float, 1.0, "realtime mode: simulated seconds per wall second", "", 0.01, 1000.0),
    ParameterSpec("cycle_s", float, 0.5, "simulated time between published states", "s", 1e-3, 100.0),
    ParameterSpec("step_s", float, 0.01, "RK4 integration step (<= cycle_s)", "s", 1e-5, 10.0),
    ParameterSpec("t_final_s", float, 400.0, "time limit of the run", "s", 0.0),
    ParameterSpec("command_timeout_s", float, 5.0, "lockstep: wall-time wait for a command per cycle", "s",
                  0.01, 600.0),
    ParameterSpec("startup_timeout_s", float, 20.0, "wall-time wait for guidance to appear", "s", 0.1, 600.0),
    ParameterSpec("frame_id", str, "eci", "inertial frame id stamped on states"),
    ParameterSpec("min_state_subscribers", int, 1, "start only when this many subscribers (guidance, "
                  "recorder, ...) listen to /vehicle/state", "", 1, 100),
    ParameterSpec("truth_aero", str, "tabular", "rea_single_stage: truth aerodynamics (tabular = Rea Case II/IV "
                  "mismatch against simplified guidance aero)", choices=("tabular", "simplified")),
    ParameterSpec("thrust_scale", float, 1.0, "rea_single_stage: delivered / commanded thrust", "", 0.5, 1.5),
    ParameterSpec("isp_scale", float, 1.0, "rea_single_stage: delivered / nominal Isp", "", 0.5, 1.5),
    ParameterSpec("density_scale", float, 1.0, "rea_single_stage: true / standard density", "", 0.1, 10.0),
    ParameterSpec("air_data", bool, False, "rea_single_stage: publish flush air-data readings (dynamic pressure "
                  "1 %, airspeed 0.5 % noise) as extra_state 'dynamic_pressure[Pa]', 'airspeed[m/s]'"),
    ParameterSpec("min_clock_subscribers", int, 0, "start only when this many subscribers listen to /clock",
                  "", 0, 100),
    ParameterSpec("process_noise", bool, False, "yan_pendulum: Eq. 2.100 process-noise accelerations, drawn "
                  "once per cycle and held"),
    ParameterSpec("noise_seed", int, 0, "yan_pendulum: seed of the process and measurement noise; "
                  "rea_single_stage: of the air-data noise", "", 0),
    ParameterSpec("measurement_noise", bool, False, "yan_pendulum: Eq. 2.101 measurement errors added to every "
                  "published state (the truth and the summary stay exact)"),
    ParameterSpec("actuation_delay_s", float, 0.0, "a command takes effect this long after the state it answers "
                  "(the previous one is held until then; Yan Eq. 2.104 inner-loop delay 0.012 s); < cycle_s",
                  "s", 0.0, 10.0),
    ParameterSpec("slew_start_s", float, 1085.73, "yan_npsat1_slew: orbit time of the slew start, s after the "
                  "ascending node (default: the free-t0 optimum of `ps-guidance fly npsat1-slew`)", "s", 0.0, 1e6),
    ParameterSpec("inertia_case", int, 1, "yan_magnetic: Yan Sec. 3.4.6.2.2 inertia case (1: 5, 5.1, 2; "
                  "2: 5.1, 2, 5 kg m^2)", "", 1, 2),
    ParameterSpec("eccentricity", float, 0.1, "yan_magnetic: orbit eccentricity (perigee altitude 560 km)", "",
                  0.0, 0.5),
    ParameterSpec("initial_libration_deg", float, 0.0, "yan_magnetic: initial roll = pitch = yaw w.r.t. the "
                  "orbit frame (0 = Yan's zero initial conditions)", "deg", -60.0, 60.0),
)


def main(args: list[str] | None = None) -> int:
    end_with_parent()
    require_loopback()
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    from ps_guidance_msgs.msg import GuidanceCommand, VehicleState

    from ps_guidance.ros import parameters
    from ps_guidance.ros.conversions import seconds_to_time

    class SimNode(Node):
        def __init__(self):
            super().__init__("sim_node")
            self.params = parameters.declare(self, SIM_PARAMETERS)
            if self.params["step_s"] > self.params["cycle_s"]:
                raise ParameterError("step_s must not exceed cycle_s")
            if self.params["actuation_delay_s"] >= self.params["cycle_s"]:
                raise ParameterError("actuation_delay_s must be shorter than cycle_s")
            scenario_class = SCENARIOS[self.params["scenario"]]
            options = {"t_final_s": self.params["t_final_s"]}
            if self.params["scenario"] == "rea_single_stage":
                options.update(aero=self.params["truth_aero"], thrust_scale=self.params["thrust_scale"],
                               isp_scale=self.params["isp_scale"], density_scale=self.params["density_scale"],
                               air_data=self.params["air_data"], noise_seed=self.params["noise_seed"])
            elif self.params["scenario"] == "yan_pendulum":
                options.update(process_noise=self.params["process_noise"], noise_seed=self.params["noise_seed"],
                               measurement_noise=self.params["measurement_noise"])
            elif self.params["scenario"] == "yan_npsat1_slew":
                options.update(start_time_s=self.params["slew_start_s"])
            elif self.params["scenario"] == "yan_magnetic":
                options.update(inertia_case=self.params["inertia_case"], eccentricity=self.params["eccentricity"],
                               initial_angle_deg=self.params["initial_libration_deg"])
            self.scenario = scenario_class(**options)
            self.scenario_radius = (self.scenario.vehicle.planet.radius if hasattr(self.scenario, "vehicle")
                                    else 6_378_137.0)
            self.state_pub = self.create_publisher(VehicleState, "/vehicle/state", 10)
            self.clock_pub = self.create_publisher(Clock, "/clock", 10)
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.summary_pub = self.create_publisher(String, "/sim/summary", latched)
            self.command_sub = self.create_subscription(GuidanceCommand, "/guidance/command", self._on_command, 50)
            self.cond = threading.Condition()
            self.latest_command: GuidanceCommand | None = None

        def _on_command(self, msg: GuidanceCommand):
            with self.cond:
                self.latest_command = msg
                self.cond.notify_all()

        def wait_for_command(self, sequence: int, timeout_s: float) -> GuidanceCommand | None:
            deadline = time.monotonic() + timeout_s
            with self.cond:
                while True:
                    cmd = self.latest_command
                    if cmd is not None and cmd.state_sequence >= sequence:
                        return cmd
                    remaining = deadline - time.monotonic()
                    if remaining <= 0 or not rclpy.ok():
                        return None
                    self.cond.wait(remaining)

        def publish_state(self, t: float, x: np.ndarray, sequence: int):
            self._last_published_t = t
            stamp = seconds_to_time(t)
            clock = Clock()
            clock.clock = stamp
            self.clock_pub.publish(clock)
            msg = VehicleState()
            msg.header.stamp, msg.header.frame_id = stamp, self.params["frame_id"]
            msg.sequence, msg.mission_time = sequence, t
            if hasattr(self.scenario, "message_fields"):    # scenarios with attitude and their own state vector
                fields = self.scenario.message_fields(t, x)
                position, velocity, mass, extra = (fields["position"], fields["velocity"], fields["mass"],
                                                   fields["extra"])
                msg.extra_state_names = list(extra.keys())
                msg.extra_state = [float(v) for v in extra.values()]
                if "attitude" in fields:
                    msg.has_attitude = True
                    (msg.attitude.x, msg.attitude.y, msg.attitude.z,
                     msg.attitude.w) = (float(v) for v in fields["attitude"])
                    (msg.angular_velocity.x, msg.angular_velocity.y,
                     msg.angular_velocity.z) = (float(v) for v in fields["angular_velocity"])
            elif hasattr(self.scenario, "vehicle_state"):     # scenarios with their own state vector
                position, velocity, mass, extra = self.scenario.vehicle_state(x)
                msg.extra_state_names = list(extra.keys())
                msg.extra_state = [float(v) for v in extra.values()]
            else:
                position, velocity, mass = x[0:3], x[3:6], x[6]
            msg.position.x, msg.position.y, msg.position.z = (float(v) for v in position)
            msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(v) for v in velocity)
            msg.mass = float(mass)
            self.state_pub.publish(msg)

        def run(self) -> dict:
            p = self.params
            log = self.get_logger()
            # Wait (bounded) until guidance listens, so the first state is not lost.
            deadline = time.monotonic() + p["startup_timeout_s"]
            while (self.state_pub.get_subscription_count() < p["min_state_subscribers"]
                   or self.clock_pub.get_subscription_count() < p["min_clock_subscribers"]
                   or self.command_sub.get_publisher_count() == 0):
                if time.monotonic() > deadline:
                    raise TimeoutError(
                        f"guidance did not appear within {p['startup_timeout_s']} s (state subscribers: "
                        f"{self.state_pub.get_subscription_count()} of {p['min_state_subscribers']}, clock "
                        f"subscribers: {self.clock_pub.get_subscription_count()} of {p['min_clock_subscribers']}, command "
                        f"publishers: {self.command_sub.get_publisher_count()})")
                time.sleep(0.05)
            time.sleep(0.3)   # let the reverse direction of discovery settle too
            # scenarios on an orbit start at their epoch (mission time = orbit time of the field model)
            t_start = float(getattr(self.scenario, "start_time_s", 0.0))
            t, x, sequence = t_start, self.scenario.initial_state(), 0
            control, burnt_out = None, False
            max_q, max_accel = 0.0, 0.0
            timeouts, statuses, cycles = 0, {}, 0
            wall_start = time.monotonic()
            next_report = 0.0
            end = None
            n_steps = max(1, int(round(p["cycle_s"] / p["step_s"])))
            h = p["cycle_s"] / n_steps
            while end is None and rclpy.ok():
                sequence += 1
                self.publish_state(t, x, sequence)
                previous_control = control
                if p["mode"] == "lockstep":
                    cmd = self.wait_for_command(sequence, p["command_timeout_s"])
                    if cmd is None:
                        timeouts += 1
                        log.warning(f"no command for state {sequence} within {p['command_timeout_s']} s",
                                    throttle_duration_sec=2.0)
                elif sequence == 1:
                    # Real time gives guidance one cycle to answer each state, but discovery is not symmetric
                    # in time: the sim can see guidance's state reader before that reader has matched the sim's
                    # writer, and a state published then is lost. Seen when a Cyclone DDS peer
                    # joined at the same moment (Fast DDS logged "Inconsistent TypeObject" for its types and
                    # matched late): the sim stopped at state 1, "guidance is not flying". So the first state is
                    # repeated until guidance answers it (bounded), and the real-time clock starts then.
                    handshake_deadline = time.monotonic() + p["startup_timeout_s"]
                    while (cmd := self.wait_for_command(1, 0.5)) is None:
                        if time.monotonic() > handshake_deadline or not rclpy.ok():
                            raise TimeoutError(f"guidance did not answer the first state within "
                                               f"{p['startup_timeout_s']} s")
                        self.publish_state(t, x, 1)
                    wall_start = time.monotonic() - p["cycle_s"] / p["speed"]
                else:
                    target_wall = wall_start + (t - t_start + p["cycle_s"]) / p["speed"]
                    time.sleep(max(0.0, target_wall - time.monotonic()))
                    cmd = self.latest_command
                if cmd is not None:
                    statuses[cmd.status] = statuses.get(cmd.status, 0) + 1
                    if cmd.status == GuidanceCommand.STATUS_CUTOFF:
                        end = "guidance cutoff"
                        break
                    if cmd.status not in (GuidanceCommand.STATUS_WAITING,):
                        control = self.scenario.control_from_command(cmd)
                # actuation delay: a new command acts only after the first delay_steps steps of the cycle
                delay_steps = (int(round(p["actuation_delay_s"] / h)) if previous_control is not None
                               and control is not previous_control else 0)
                if control is None:
                    raise RuntimeError(f"no usable command for state {sequence}; guidance is not flying")
                t_cycle_start = t
                cutoff_at = cmd.cutoff_time if cmd is not None else math.nan
                if (math.isfinite(cutoff_at) and cutoff_at > 0.0
                        and t_cycle_start <= cutoff_at < t_cycle_start + p["cycle_s"]):
                    # engine cutoff scheduled inside this cycle: burn exactly up to it, then end
                    remaining = cutoff_at - t_cycle_start
                    steps = int(math.ceil(remaining / h - 1e-9))
                    for i in range(steps):
                        dt = min(h, remaining - i * h)
                        x = rk4_step(self.scenario.derivative, t_cycle_start + i * h, x, control, dt)
                        q_pa, accel_g = self.scenario.monitor(t_cycle_start + i * h + dt, x, control)
                        max_q, max_accel = max(max_q, q_pa), max(max_accel, accel_g)
                    t = cutoff_at
                    end = "guidance cutoff"
                    break
                off_at = getattr(cmd, "engine_off_time", math.nan) if cmd is not None else math.nan
                if not (math.isfinite(off_at) and hasattr(self.scenario, "engine_off")
                        and t_cycle_start < off_at < t_cycle_start + p["cycle_s"]):
                    off_at = math.inf
                for i in range(n_steps):
                    acting = previous_control if i < delay_steps else control
                    a, b = t_cycle_start + i * h, t_cycle_start + (i + 1) * h
                    if a < off_at < b:
                        # a coast begins inside this step: burn exactly up to it, then engine off
                        x = rk4_step(self.scenario.derivative, a, x, acting, off_at - a)
                        acting = self.scenario.engine_off(acting)
                        x = rk4_step(self.scenario.derivative, off_at, x, acting, b - off_at)
                    else:
                        if a >= off_at:
                            acting = self.scenario.engine_off(acting)
                        x = rk4_step(self.scenario.derivative, a, x, acting, h)
                    q_pa, accel_g = self.scenario.monitor(b, x, acting)
                    max_q, max_accel = max(max_q, q_pa), max(max_accel, accel_g)
                cycles += 1
                t = t_start + cycles * p["cycle_s"]   # no drift from summing steps: cycle k is at k * cycle_s
                if self.scenario.burnout_mass_kg is not None:
                    burnt_out = burnt_out or x[6] <= self.scenario.burnout_mass_kg
                end = self.scenario.end_reason(t, x, burnt_out)
                if t >= next_report:
                    if hasattr(self.scenario, "progress"):
                        log.info(self.scenario.progress(t, x))
                    else:
                        alt_km = (np.linalg.norm(x[0:3]) - self.scenario_radius) / 1e3
                        log.info(f"t={t:7.1f} s  alt={alt_km:8.2f} km  |v|={np.linalg.norm(x[3:6]):8.1f} m/s  "
                                 f"m={x[6]:8.1f} kg")
                    next_report = t + getattr(self.scenario, "report_every_s", 10.0)
            if t > self._last_published_t:   # the final state (after a scheduled cutoff or the last cycle)
                sequence += 1
                self.publish_state(t, x, sequence)
            summary = {"scenario": p["scenario"], "truth_aero": p["truth_aero"], "mode": p["mode"], "end": end or "shutdown",
                       "states_published": sequence, "command_timeouts": timeouts,
                       "status_counts": {str(k): v for k, v in sorted(statuses.items())},
                       "wall_time_s": time.monotonic() - wall_start, "max_q_pa": max_q,
                       "max_sensed_accel_g": max_accel, **self.scenario.summary(t, x)}
            self.summary_pub.publish(String(data=json.dumps(summary)))
            return summary

    rclpy.init(args=args if args is not None else sys.argv)
    try:
        node = SimNode()
    except ParameterError as exc:
        print(f"sim_node: {exc}", file=sys.stderr)
        rclpy.shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    code = 0
    try:
        summary = node.run()
        print("SIM_SUMMARY " + json.dumps(summary), flush=True)
        time.sleep(0.5)   # let the latched summary and last state reach late subscribers
    except TimeoutError as exc:
        print(f"sim_node: {exc}", file=sys.stderr)
        code = 3
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
