# Command from guidance to the vehicle (the simulator here), published at a
# steady rate even when the solver fails: the status says what it is worth.

# status: what the command is based on.
uint8 STATUS_OK = 0                     # from a plan solved to tolerance in time
uint8 STATUS_FALLBACK_PREVIOUS_PLAN = 1 # latest solve failed / timed out; flying the last good plan
uint8 STATUS_SOLVER_FAILED = 2          # no usable plan at all; command is a safe default
uint8 STATUS_INFEASIBLE_RELAXED = 3     # state violated a path limit; plan solved with relaxed limits
uint8 STATUS_STALE_STATE = 4            # no fresh valid state; extrapolating the current plan
uint8 STATUS_COAST = 5                  # planned zero thrust (coast arc); attitude held or slewing
uint8 STATUS_CUTOFF = 6                 # target reached: engine cut off, guidance finished
uint8 STATUS_WAITING = 7                # no state received yet (start-up); zero thrust
uint8 STATUS_INVALID_STATE = 8          # last state rejected (NaN/Inf, wrong frame, out of order)

# stamp: time the command is valid for (ROS time). frame_id: inertial frame
# of the vectors below (same as VehicleState.header.frame_id).
std_msgs/Header header
uint8 status
# Short human-readable reason for a status other than OK (empty when OK).
string status_reason

# Thrust magnitude, N (>= 0).
float64 thrust
# Unit thrust direction, inertial frame (equals body +X rotated by attitude).
geometry_msgs/Vector3 thrust_direction
# Thrust vector = thrust * thrust_direction, N, inertial frame.
geometry_msgs/Vector3 thrust_vector
# Commanded attitude: body -> inertial rotation, ROS order (x, y, z, w),
# Hamilton convention, unit norm, sign kept continuous between commands.
geometry_msgs/Quaternion attitude

# Identifier of the plan this command was interpolated from (0 = none), and
# plan_age: s of simulation time since that plan's initial time.
uint64 plan_id
float64 plan_age
# Sequence number of the last accepted VehicleState (0 = none), and its age
# at the command stamp, s.
uint64 state_sequence
float64 state_age

# Flight phase / stage index the command belongs to.
uint8 phase_index

# Scenario-specific controls (e.g. "cart_force[N]", "dipole_x[A*m^2]") as
# parallel arrays; the unit is part of the name. Empty for launch.
string[] control_names
float64[] control_values

# Scheduled engine cutoff: mission time, s, at which guidance ends the burn on the target condition
# (insertion). NaN (or <= 0, the message default) when none is scheduled yet. A vehicle (the simulator here) that integrates between
# commands cuts the engine at this instant instead of at the next command, so insertion accuracy does
# not depend on the command period (at 4 g, 0.1 s of extra burn is 39 m/s).
float64 cutoff_time

# Scheduled engine-off (mid-flight): mission time, s, at which the current burn ends and a coast begins
# (the flight goes on; a later command re-ignites). NaN when the plan has no cut-off before its end. A
# vehicle that integrates between commands turns the engine off at this instant instead of at the next
# command: at 4 g, 0.1 s of extra burn before a coast is 4 m/s, i.e. ~14 km of apogee.
float64 engine_off_time
