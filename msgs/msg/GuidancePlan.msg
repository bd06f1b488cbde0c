# The whole trajectory of the latest solve at its collocation nodes, for
# visualisation, recording and replay. Published after every solve attempt.

# stamp: ROS time at which the solve finished. frame_id: inertial frame.
std_msgs/Header header

# Monotonic plan identifier (GuidanceCommand.plan_id refers to it).
uint64 plan_id
# Status as in GuidanceCommand (OK, FALLBACK_PREVIOUS_PLAN when this attempt
# failed and the previous plan stays in force, ...).
uint8 status
# Solver return status of this attempt as the solver states it (e.g.
# "SOLVED", "TIME_LIMIT" with IPOPT's own string kept in the engine's
# records). After a failed attempt (status FALLBACK_PREVIOUS_PLAN) the
# trajectory below is the plan still in force, while solver_status,
# iterations and solve_time describe the failed attempt.
string solver_status
# Name of the optimal-control problem being solved.
string problem
# Sequence number of the VehicleState the plan starts from.
uint64 state_sequence

# Solve statistics: iterations, wall time of the solve, s; objective value
# (in the problem's own units and sense); largest collocation defect (scaled).
uint32 iterations
float64 solve_time
float64 objective
float64 max_defect

# Variable names with units in brackets, e.g. "h[m]", "T[N]".
string[] state_names
string[] control_names

# times: mission time of each node, s (size num_nodes). Nodes are in time
# order across phases and segments; a phase boundary appears twice (once
# per side) so state jumps such as staging mass drops are represented.
uint32 num_nodes
float64[] times
# states / controls / costates: row-major num_nodes x len(state_names)
# (resp. len(control_names)); costates empty when not estimated. Costates are
# in cost units per state unit.
float64[] states
float64[] controls
float64[] costates
# Index of the first node of each phase (size = number of phases).
uint32[] phase_start_index
