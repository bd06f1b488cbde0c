# Parameters of sim_node, generated from its schema (scripts/update_readme_params.py).
# Use: sim_node --ros-args --params-file THIS_FILE
sim_node:
  ros__parameters:
    # truth model to integrate (one of vertical_ascent, rea_single_stage, yan_pendulum)
    scenario: "vertical_ascent"
    # time mode (one of lockstep, realtime)
    mode: "lockstep"
    # realtime mode: simulated seconds per wall second
    speed: 1.0
    # simulated time between published states [s]
    cycle_s: 0.5
    # RK4 integration step (<= cycle_s) [s]
    step_s: 0.01
    # time limit of the run [s]
    t_final_s: 400.0
    # lockstep: wall-time wait for a command per cycle [s]
    command_timeout_s: 5.0
    # wall-time wait for guidance to appear [s]
    startup_timeout_s: 20.0
    # inertial frame id stamped on states
    frame_id: "eci"
    # start only when this many subscribers (guidance, recorder, ...) listen to /vehicle/state
    min_state_subscribers: 1
    # rea_single_stage: truth aerodynamics (tabular = Rea Case II/IV mismatch against simplified guidance aero) (one of tabular, simplified)
    truth_aero: "tabular"
    # rea_single_stage: delivered / commanded thrust
    thrust_scale: 1.0
    # rea_single_stage: delivered / nominal Isp
    isp_scale: 1.0
    # rea_single_stage: true / standard density
    density_scale: 1.0
    # start only when this many subscribers listen to /clock
    min_clock_subscribers: 0
    # yan_pendulum: Eq. 2.100 process-noise accelerations, drawn once per cycle and held
    process_noise: false
    # yan_pendulum: seed of the process noise
    noise_seed: 0
