# Parameters of guidance_node, generated from its schema (scripts/update_readme_params.py).
# Use: guidance_node --ros-args --params-file THIS_FILE
guidance_node:
  ros__parameters:
    # guidance law / engine to run (one of vertical_ascent, pseudospectral, pendulum)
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
    # pseudospectral: flight case whose guidance NLP, mesh and engine settings to use (ps-guidance fly CASE) (one of ours-IV, ours-III, rea-IV, rea-III, rea-II, rea-I)
    case: "ours-IV"
    # pseudospectral/pendulum: mission time between re-solves (0 = the case's cycle; pendulum 0.5 s) [s]
    guidance_period_s: 0.0
    # pseudospectral/pendulum: wall-time budget per re-solve (0 = the case's budget; pendulum 0.5 s) [s]
    solve_budget_s: 0.0
    # pseudospectral/pendulum: answer a state that triggers a re-solve only after that re-solve (deterministic runs with a lockstep simulator)
    lockstep: false
    # pendulum: LGL points of the receding window
    pendulum_points: 32
    # pendulum: receding window length [s]
    pendulum_horizon_s: 10.0
    # pendulum: LTV tracking QP of the outer plan at every state (Yan's inner loop, Eq. 2.85 bound on the total force)
    pendulum_inner_loop: true
