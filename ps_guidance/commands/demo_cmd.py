"""``ps-guidance demo``, ``bag-info``, ``bag-repair`` and ``ros-run``.

``demo`` starts three real processes on loopback DDS — the bag recorder,
guidance_node and sim_node — flies the scenario to its end, stops every child
by PID, and prints the run summary and where the bag went.
"""
from __future__ import annotations

import json
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Mapping

DEMO_CASES = ("ours-IV", "ours-III", "ours-IV-coast", "ours-III-coast", "rea-IV", "rea-III", "rea-II", "rea-I")
YAN_CASES = ("yan-pendulum", "yan-slew", "yan-magnetic")
PENDULUM_OUTER_DELAY_S, PENDULUM_INNER_DELAY_S = 0.12, 0.012     # Yan Eq. 2.104
DEFAULT_BAG_ROOT = Path(os.environ.get("PS_GUIDANCE_BAGS", Path.cwd() / "bags"))
#: Set by the venv's loopback guard (scripts/ps_guidance_dds_guard.pth) to the ROS_DOMAIN_ID it defaulted.
GUARD_DEFAULTED_DOMAIN_VARIABLE = "PS_GUIDANCE_DOMAIN_DEFAULTED"


def register(sub) -> None:
    demo = sub.add_parser("demo", help="closed-loop demo over DDS (sim_node + guidance_node), recorded to bags/")
    demo.add_argument("--case", default="ours-IV", choices=["vertical-ascent", *DEMO_CASES, *YAN_CASES],
                      help="flight case (default: %(default)s: Rea's Table 8.1 ascent, tabular aero in the truth, "
                           "simplified in guidance); vertical-ascent = plumbing demo without optimisation; "
                           "yan-pendulum = Yan's inverted pendulum on a cart (receding horizon + inner loop); "
                           "yan-slew = NPSAT1 time-optimal magnetic slew (shrinking horizon); yan-magnetic = "
                           "PS magnetic control law in the e = 0.1 orbit")
    demo.add_argument("--cycle", type=float, default=None, metavar="S",
                      help="simulated time between states/commands (default 0.5 s vertical, 0.1 s launch, "
                           "0.05 s pendulum, 1 s slew, 50 s magnetic)")
    demo.add_argument("--duration", type=float, default=None, metavar="S",
                      help="simulated time to fly (yan-pendulum 10 s; yan-magnetic 15000 s = 300 updates)")
    demo.add_argument("--period", type=float, default=None, metavar="S",
                      help="guidance re-plan / gain-update period (default: the law's; slew 10 s, magnetic 50 s)")
    demo.add_argument("--process-noise", action="store_true",
                      help="yan-pendulum: Eq. 2.100 process noise in the truth (seeded by --seed)")
    demo.add_argument("--measurement-noise", action="store_true",
                      help="yan-pendulum: Eq. 2.101 measurement errors on the published states (seeded by --seed)")
    demo.add_argument("--ekf", action="store_true", help="yan-pendulum: guidance filters the states with the EKF")
    demo.add_argument("--delays", action="store_true",
                      help="yan-pendulum: Eq. 2.104 delays, 0.12 s outer (guidance) and 0.012 s inner (the cart "
                           "gets each command that late), compensated by state prediction")
    demo.add_argument("--no-compensation", action="store_true",
                      help="yan-pendulum with --delays: fly the late results instead of predicting the state")
    demo.add_argument("--points", type=int, default=None, help="yan-pendulum: LGL points (default 32)")
    demo.add_argument("--inertia-case", type=int, choices=(1, 2), default=1,
                      help="yan-magnetic: inertia case of truth and guidance (default 1)")
    demo.add_argument("--initial-libration", type=float, default=0.0, metavar="DEG",
                      help="yan-magnetic: initial roll = pitch = yaw (default 0: Yan's zero initial conditions)")
    demo.add_argument("--seed", type=int, default=0, help="yan-pendulum: process/measurement-noise seed")
    demo.add_argument("--density-scale", type=float, default=1.0, metavar="X",
                      help="launch cases: the truth air's density, times US 1976 (the ours-* vehicles' air data "
                           "let guidance estimate it in flight)")
    demo.add_argument("--realtime", type=float, metavar="SPEED", default=None,
                      help="run in real time at SPEED x wall clock instead of lockstep")
    demo.add_argument("--bag", type=Path, default=None, help="bag directory (default: bags/<time>_<case>)")
    demo.add_argument("--timeout", type=float, default=900.0, help="wall-time limit of the whole run, s")
    demo.add_argument("--derivatives", choices=("case", "compiled", "virtual-machine"), default="case",
                      help="launch cases: guidance_node's derivatives parameter: compiled C (cached in "
                           "$PS_GUIDANCE_CACHE or ~/.cache/ps_guidance; the first run compiles, ~2 min for "
                           "ours-IV-coast), CasADi's virtual machine, or the case's (ours-*-coast compiled)")
    demo.add_argument("--json", action="store_true", help="print one JSON object (summary + bag) at the end")
    demo.add_argument("--quiet", action="store_true", help="do not echo the nodes' output")
    demo.add_argument("--observers", type=int, default=0, metavar="N",
                      help="also wait for N more /vehicle/state subscribers (e.g. a live plot) before flying")
    demo.set_defaults(func=run_demo)

    info = sub.add_parser("bag-info", help="topics, types and message counts of a recorded bag")
    info.add_argument("bag", type=Path)
    info.set_defaults(func=run_bag_info)

    repair = sub.add_parser("bag-repair", help="restore the summary of a bag whose recorder was killed")
    repair.add_argument("bag", type=Path)
    repair.set_defaults(func=run_bag_repair)

    replay = sub.add_parser("replay", help="republish a bag over DDS with its timing (/clock included), or "
                                           "re-run guidance on its states and compare the commands")
    replay.add_argument("bag", type=Path)
    replay.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    replay.add_argument("--re-guidance", action="store_true",
                        help="feed the recorded states to a fresh guidance_node and compare its commands")
    replay.add_argument("--json", action="store_true")
    replay.set_defaults(func=run_replay_cmd)

    ros_run = sub.add_parser("ros-run", help="stand-in for `ros2 run PKG EXE` (same ament index lookup)")
    ros_run.add_argument("package")
    ros_run.add_argument("executable")
    ros_run.add_argument("rest", nargs="*", help="arguments passed through (use -- before --ros-args)")
    ros_run.set_defaults(func=run_ros_run)


def choose_domain_id(environ: Mapping[str, str]) -> int:
    """The demo's DDS domain: ``ROS_DOMAIN_ID`` if someone chose it, else one private to this run (by PID).

    The venv's guard gives every interpreter the same default domain, so two demos on one machine would
    cross-talk on it. A domain still equal to the value the guard recorded was chosen by nobody; comparing
    the value, not only the marker's presence, keeps a domain a parent set after its own guard ran (as
    tests/conftest.py does) and passed on together with the inherited marker.
    """
    from ps_guidance.ros.processes import private_domain_id

    domain = environ.get("ROS_DOMAIN_ID")
    if domain is None or environ.get(GUARD_DEFAULTED_DOMAIN_VARIABLE) == domain:
        return private_domain_id()
    return int(domain)


def run_demo(args) -> int:
    from ps_guidance.ros.processes import ManagedProcess, loopback_environment, python_module_argv, ros_args

    if args.derivatives != "case" and (args.case == "vertical-ascent" or args.case in YAN_CASES):
        print(f"--derivatives applies to the launch cases ({', '.join(DEMO_CASES)}), not {args.case}",
              file=sys.stderr)
        return 2
    domain = choose_domain_id(os.environ)
    env = loopback_environment(domain)
    env.pop(GUARD_DEFAULTED_DOMAIN_VARIABLE, None)      # the children's domain is chosen, not the guard's default
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    bag = args.bag or DEFAULT_BAG_ROOT / f"{stamp}_{args.case}"
    bag.parent.mkdir(parents=True, exist_ok=True)
    logs = bag.parent / f".{bag.name}.logs"
    logs.mkdir(exist_ok=True)
    echo = None if (args.quiet or args.json) else (lambda line: print(line, flush=True))
    say = (lambda text: print(text, file=sys.stderr, flush=True)) if args.json else (lambda t: print(t, flush=True))
    say(f"demo: case {args.case}, {'lockstep' if args.realtime is None else f'real time x{args.realtime}'}, "
        f"DDS domain {domain} on loopback, bag {bag}")

    # guidance + recorder (+ observers) must listen before the first state goes out
    sim_params = {"min_state_subscribers": 2 + args.observers, "min_clock_subscribers": 2}
    guidance_params = {"use_sim_time": True}
    compiles = False                    # the guidance node compiles its NLPs' derivatives before it is up
    if args.case == "vertical-ascent":
        sim_params.update(scenario="vertical_ascent", cycle_s=args.cycle or 0.5)
    elif args.case == "yan-pendulum":
        cycle = args.cycle or 0.05
        sim_params.update(scenario="yan_pendulum", cycle_s=cycle, step_s=min(0.002, cycle),
                          t_final_s=args.duration or 10.0, command_timeout_s=30.0,
                          process_noise=bool(args.process_noise), measurement_noise=bool(args.measurement_noise),
                          noise_seed=args.seed)
        guidance_params.update(law="pendulum", lockstep=args.realtime is None, stale_after_s=30.0,
                               pendulum_ekf=bool(args.ekf))
        if args.points:
            guidance_params.update(pendulum_points=args.points)
        if args.period:
            guidance_params.update(guidance_period_s=args.period)
        if args.delays:
            sim_params.update(actuation_delay_s=PENDULUM_INNER_DELAY_S)
            guidance_params.update(pendulum_outer_delay_s=PENDULUM_OUTER_DELAY_S,
                                   pendulum_inner_delay_s=PENDULUM_INNER_DELAY_S,
                                   pendulum_delay_compensation=not args.no_compensation)
    elif args.case == "yan-slew":
        cycle = args.cycle or 1.0
        sim_params.update(scenario="yan_npsat1_slew", cycle_s=cycle, step_s=min(0.1, cycle), t_final_s=600.0,
                          command_timeout_s=120.0)
        guidance_params.update(law="npsat1_slew", lockstep=args.realtime is None, stale_after_s=120.0)
        if args.period:
            guidance_params.update(guidance_period_s=args.period)
    elif args.case == "yan-magnetic":
        cycle = args.cycle or 50.0
        sim_params.update(scenario="yan_magnetic", cycle_s=cycle, step_s=min(1.0, cycle),
                          t_final_s=args.duration or 15_000.0, command_timeout_s=30.0,
                          inertia_case=args.inertia_case, initial_libration_deg=args.initial_libration)
        guidance_params.update(law="magnetic", magnetic_case=args.inertia_case, stale_after_s=600.0)
        if args.period:
            guidance_params.update(guidance_period_s=args.period)
    else:
        from ps_guidance.flight.cases import case_named, with_derivatives

        case = case_named(args.case)
        sim_params.update(scenario="rea_single_stage", truth_aero=case.truth_aero, cycle_s=args.cycle or 0.1,
                          step_s=min(0.02, args.cycle or 0.1), t_final_s=case.max_time_s, command_timeout_s=60.0,
                          density_scale=float(args.density_scale), air_data=case.air_data is not None)
        guidance_params.update(law="pseudospectral", case=args.case, lockstep=args.realtime is None,
                               stale_after_s=30.0, derivatives=args.derivatives)
        compiles = with_derivatives(case, args.derivatives).guidance.compiled_derivatives
        if args.realtime is None:
            # Lockstep: simulated time waits for each re-solve, so a wall-time budget would only make the
            # flight depend on machine load. Converge instead (the budget still caps a runaway solve).
            guidance_params.update(solve_budget_s=10.0)
    if args.realtime is not None:
        sim_params.update(mode="realtime", speed=float(args.realtime))
    children: list[ManagedProcess] = []
    wall_start = time.monotonic()
    try:
        recorder = ManagedProcess("recorder", python_module_argv("ps_guidance.recording.recorder", "--output",
                                                                   str(bag)), env, logs / "recorder.log", echo)
        children.append(recorder)
        recorder.wait_for_line("RECORDER_READY", 60.0)
        guidance = ManagedProcess("guidance", python_module_argv("ps_guidance.ros.guidance_node",
                                                                 *ros_args(guidance_params)), env,
                                  logs / "guidance.log", echo)
        children.append(guidance)
        say("demo: waiting for guidance (pre-flight solve) ...")
        # a cold cache of compiled derivatives makes the node compile before its pre-flight solve
        guidance.wait_for_line("guidance_node up", 300.0 + (900.0 if compiles else 0.0))
        for topic in ("/guidance/command", "/guidance/thrust", "/guidance/attitude"):
            recorder.wait_for_line(f"RECORDER_MATCHED {topic}", 30.0)
        sim = ManagedProcess("sim", python_module_argv("sim_node.node", *ros_args(sim_params)), env,
                             logs / "sim.log", echo)
        children.append(sim)
        line = sim.wait_for_line("SIM_SUMMARY", args.timeout)
        summary = json.loads(line.split(" ", 1)[1])
        sim.wait(10.0)
    finally:
        # Stop in reverse order so the recorder sees everything the nodes sent.
        codes = {child.name: child.stop() for child in reversed(children)}
    summary["bag"] = str(bag)
    summary["demo_wall_time_s"] = time.monotonic() - wall_start
    summary["exit_codes"] = codes
    from ps_guidance.recording.bag import bag_is_complete
    summary["bag_complete"] = bag_is_complete(bag)
    if args.json:
        print(json.dumps(summary))
    elif args.case == "yan-pendulum":
        print_pendulum_summary(summary)
    elif args.case == "yan-slew":
        print_slew_summary(summary)
    elif args.case == "yan-magnetic":
        print_magnetic_summary(summary)
    else:
        print_summary(summary)
    ok = summary.get("end") in ("apogee", "guidance cutoff", "time limit") and summary["bag_complete"]
    if args.case in ("yan-pendulum", "yan-magnetic"):
        ok = ok and summary.get("end") == "time limit"
    elif args.case == "yan-slew":
        ok = ok and summary.get("end") == "guidance cutoff"
    elif args.case != "vertical-ascent":
        ok = ok and summary.get("end") == "guidance cutoff"
    return 0 if ok else 1


def print_summary(summary: dict) -> None:
    rows = [("end of run", summary.get("end")), ("final time, s", f"{summary.get('final_time_s', 0):.2f}"),
            ("final altitude, km", f"{summary.get('final_altitude_km', 0):.3f}"),
            ("final speed, km/s", f"{summary.get('final_speed_km_s', 0):.4f}"),
            ("final mass fraction", f"{summary.get('final_mass_fraction', 0):.6f}"),
            *[(label, fmt.format(summary[key])) for label, key, fmt in (
                ("eccentricity", "eccentricity", "{:.6f}"), ("inclination, deg", "inclination_deg", "{:.4f}"),
                ("mass fraction after impulsive trim burn", "trim_mass_fraction", "{:.6f}"),
                ("max q (every integration step), Pa", "max_q_pa", "{:.0f}"),
                ("max sensed acceleration, g", "max_sensed_accel_g", "{:.3f}")) if key in summary],
            ]
    _print_rows(rows, summary)


def _print_rows(rows: list, summary: dict) -> None:
    """Print a scenario's rows followed by the run facts every demo has, as an aligned table."""
    rows = rows + [("states published", summary.get("states_published")),
                   ("command timeouts", summary.get("command_timeouts")),
                   ("command status counts", summary.get("status_counts")),
                   ("wall time, s", f"{summary.get('demo_wall_time_s', 0):.1f}"),
                   ("bag", summary.get("bag"))]
    width = max(len(r[0]) for r in rows)
    print("\n".join(f"  {name:<{width}}  {value}" for name, value in rows))


def print_pendulum_summary(summary: dict) -> None:
    fmt = (lambda v, f="{:.3f}": "never" if v is None else f.format(v))
    th = summary.get("thresholds", {})
    rows = [("end of run", summary.get("end")), ("final time, s", fmt(summary.get("final_time_s"), "{:.2f}")),
            ("initial force, N", fmt(summary.get("initial_force_N"))),
            ("max |force|, N", fmt(summary.get("max_abs_force_N"))),
            (f"pendulum settle (|theta| < {th.get('pendulum_still_deg')} deg), s",
             fmt(summary.get("pendulum_settle_s"), "{:.2f}")),
            (f"cart settle (|x| < {th.get('cart_home_m')} m), s", fmt(summary.get("cart_settle_s"), "{:.2f}")),
            (f"cart settle (|x| < {th.get('cart_home_tight_m')} m), s",
             fmt(summary.get("cart_settle_1cm_s"), "{:.2f}")),
            ("final state x, v, theta, omega", ", ".join(f"{v:+.2e}" for v in summary.get("final_state", []))),
            ("process noise", summary.get("process_noise")),
            ("measurement noise", summary.get("measurement_noise")),
            ]
    _print_rows(rows, summary)


def print_slew_summary(summary: dict) -> None:
    fmt = (lambda v, f="{:.3f}": "never" if v is None else f.format(v))
    rows = [("end of run", summary.get("end")), ("start (orbit time), s", fmt(summary.get("start_time_s"), "{:.2f}")),
            ("slew time (to the planned end), s", fmt(summary.get("slew_time_s"), "{:.2f}")),
            ("final pointing error, deg", fmt(summary.get("final_pointing_error_deg"))),
            ("final rate error (w.r.t. the orbit frame), deg/s", fmt(summary.get("final_rate_error_deg_s"), "{:.2e}")),
            ("first within 1 deg, s after the start", fmt(summary.get("first_within_1deg_s"), "{:.1f}")),
            ("max |dipole|, A m^2", fmt(summary.get("max_abs_dipole"), "{:.2f}"))]
    _print_rows(rows, summary)


def print_magnetic_summary(summary: dict) -> None:
    angles = (lambda v: "-" if v is None else ", ".join(f"{a:.3f}" for a in v))
    rows = [("end of run", summary.get("end")),
            ("inertia case, eccentricity", f"{summary.get('inertia_case')}, {summary.get('eccentricity')}"),
            ("flown, orbits", f"{summary.get('duration_orbits', 0):.2f}"),
            ("max |roll, pitch, yaw| last orbit, deg", angles(summary.get("max_abs_euler_last_orbit_deg"))),
            ("  sampled at the state times, deg", angles(summary.get("max_abs_euler_last_orbit_sampled_deg"))),
            *[(f"  orbit {k + 1}, deg", angles(v)) for k, v in enumerate(summary.get("max_abs_euler_per_orbit_deg", []))],
            ("max |dipole| last orbit, A m^2", f"{summary.get('max_abs_dipole_last_orbit', 0):.4f}")]
    _print_rows(rows, summary)


def run_bag_info(args) -> int:
    import yaml

    meta_path = args.bag / "metadata.yaml"
    if not meta_path.is_file():
        print(f"error: {meta_path} not found (is {args.bag} a bag directory?)", file=sys.stderr)
        return 2
    info = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
    print(f"bag {args.bag}: {info['message_count']} messages, {info['duration']['nanoseconds'] / 1e9:.2f} s, "
          f"storage {info['storage_identifier']}")
    for t in info["topics_with_message_count"]:
        print(f"  {t['topic_metadata']['name']:<22} {t['topic_metadata']['type']:<40} {t['message_count']}")
    return 0


def run_bag_repair(args) -> int:
    from ps_guidance.recording.bag import repair_bag

    kept = repair_bag(args.bag)
    print(f"{args.bag}: complete already" if kept < 0 else f"{args.bag}: repaired, {kept} messages kept")
    return 0


def run_replay_cmd(args) -> int:
    from ps_guidance.recording.replay import run_replay

    if not (args.bag / "metadata.yaml").is_file():
        print(f"error: {args.bag} is not a bag directory (no metadata.yaml)", file=sys.stderr)
        return 2
    if not args.rate > 0:
        print("error: --rate must be positive", file=sys.stderr)
        return 2
    say = (lambda t: print(t, file=sys.stderr, flush=True)) if args.json else print
    result = run_replay(args.bag, args.rate, args.re_guidance, say=say)
    if args.json:
        print(json.dumps(result))
    else:
        for topic, n in result["published"].items():
            print(f"  {topic:<22} {n} messages")
        print(f"  wall time {result['wall_time_s']:.1f} s at rate {args.rate}")
        if "comparison" in result:
            for key, value in result["comparison"].items():
                print(f"  {key:<24} {value}")
    if "comparison" in result:
        c = result["comparison"]
        return 0 if c["compared"] > 0 and c["status_mismatches"] == 0 else 1
    return 0


def run_ros_run(args) -> int:
    import subprocess

    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    try:
        prefix = get_package_prefix(args.package)
    except PackageNotFoundError:
        print(f"Package not found: {args.package}", file=sys.stderr)
        return 1
    path = Path(prefix) / "lib" / args.package / args.executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        print(f"No executable found: {path}", file=sys.stderr)
        return 1
    return subprocess.call([str(path), *args.rest])
