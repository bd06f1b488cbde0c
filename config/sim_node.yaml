# Parameters of sim_node, generated from its schema (scripts/update_readme_params.py).
# Use: sim_node --ros-args --params-file THIS_FILE
sim_node:
  ros__parameters:
    # truth model to integrate (one of vertical_ascent, rea_single_stage, yan_pendulum, yan_npsat1_slew, yan_magnetic)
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
    # rea_single_stage: publish flush air-data readings (dynamic pressure 1 %, airspeed 0.5 % noise) as extra_state 'dynamic_pressure[Pa]', 'airspeed[m/s]'
    air_data: false
    # start only when this many subscribers listen to /clock
    min_clock_subscribers: 0
    # yan_pendulum: Eq. 2.100 process-noise accelerations, drawn once per cycle and held
    process_noise: false
    # yan_pendulum: seed of the process and measurement noise; rea_single_stage: of the air-data noise
    noise_seed: 0
    # yan_pendulum: Eq. 2.101 measurement errors added to every published state (the truth and the summary stay exact)
    measurement_noise: false
    # a command takes effect this long after the state it answers (the previous one is held until then; Yan Eq. 2.104 inner-loop delay 0.012 s); < cycle_s [s]
    actuation_delay_s: 0.0
    # yan_npsat1_slew: orbit time of the slew start, s after the ascending node (default: the free-t0 optimum of `ps-guidance fly npsat1-slew`) [s]
    slew_start_s: 1085.73
    # yan_magnetic: Yan Sec. 3.4.6.2.2 inertia case (1: 5, 5.1, 2; 2: 5.1, 2, 5 kg m^2)
    inertia_case: 1
    # yan_magnetic: orbit eccentricity (perigee altitude 560 km)
    eccentricity: 0.1
    # yan_magnetic: initial roll = pitch = yaw w.r.t. the orbit frame (0 = Yan's zero initial conditions) [deg]
    initial_libration_deg: 0.0
