# Parameters of guidance_node, generated from its schema (scripts/update_readme_params.py).
# Use: guidance_node --ros-args --params-file THIS_FILE
guidance_node:
  ros__parameters:
    # guidance law / engine to run (one of vertical_ascent, pseudospectral, pendulum, npsat1_slew, magnetic)
    law: "vertical_ascent"
    # inertial frame id expected on states and stamped on commands
    frame_id: "eci"
    # rate of the steady command heartbeat [Hz]
    command_rate_hz: 10.0
    # state age (wall clock) after which commands say STALE_STATE [s]
    stale_after_s: 1.0
    # vertical_ascent: thrust while propellant remains [N]
    max_thrust_n: 15000.0
    # vertical_ascent: mass below which propellant is exhausted [kg]
    dry_mass_kg: 200.0
    # pseudospectral: flight case whose guidance NLP, mesh and engine settings to use (ps-guidance fly CASE) (one of ours-IV, ours-III, ours-IV-coast, ours-III-coast, rea-IV, rea-III, rea-II, rea-I)
    case: "ours-IV"
    # mission time between re-solves / gain updates (0 = the law's default: the case's cycle; pendulum 0.5 s; npsat1_slew 10 s; magnetic 50 s) [s]
    guidance_period_s: 0.0
    # pseudospectral/pendulum/npsat1_slew: wall-time budget per re-solve (0 = the case's budget; pendulum 0.5 s; npsat1_slew 10 s) [s]
    solve_budget_s: 0.0
    # pseudospectral: how the guidance NLPs evaluate their derivatives: compiled C (same iterates, ~2x less CPU per IPOPT iteration on ours-IV-coast; cached in $PS_GUIDANCE_CACHE or ~/.cache/ps_guidance, the first start compiles for ~2 min), CasADi's virtual machine, or as the case says (ours-*-coast compiled) (one of case, compiled, virtual-machine)
    derivatives: "case"
    # pseudospectral/pendulum/npsat1_slew: answer a state that triggers a re-solve only after that re-solve (deterministic runs with a lockstep simulator)
    lockstep: false
    # pendulum: LGL points of the receding window
    pendulum_points: 32
    # pendulum: receding window length [s]
    pendulum_horizon_s: 10.0
    # pendulum: LTV tracking QP of the outer plan at every state (Yan's inner loop, Eq. 2.85 bound on the total force)
    pendulum_inner_loop: true
    # pendulum: filter the measured states with the EKF of the offline study (Eq. 2.100 process / Eq. 2.101 measurement noise model) before guidance uses them
    pendulum_ekf: false
    # pendulum: a re-plan becomes available this long after its measurement (Yan Eq. 2.104: 0.12 s) [s]
    pendulum_outer_delay_s: 0.0
    # pendulum: the cart gets a command this long after the state it answers (Eq. 2.104: 0.012 s; the simulator's actuation_delay_s) [s]
    pendulum_inner_delay_s: 0.0
    # pendulum: with delays, plan from the state predicted across them (Yan Fig. 2.2) instead of flying the late result
    pendulum_delay_compensation: true
    # npsat1_slew: LGL points of the shrinking-horizon slew NLP, a multiple of 8 (4 segments x N/4)
    slew_points: 32
    # npsat1_slew: stop re-planning when the plan ends within this and fly it to its end (the NLP's minimum duration is 30 s) [s]
    slew_terminal_s: 40.0
    # magnetic: inertia case of the guidance model (1: 5, 5.1, 2; 2: 5.1, 2, 5 kg m^2)
    magnetic_case: 1
    # magnetic: orbit eccentricity of the guidance model (perigee altitude 560 km)
    magnetic_eccentricity: 0.1
    # magnetic: LGL points of the one-orbit PS law
    magnetic_points: 30
