# Vehicle state published by the simulator (truth plus optional navigation
# noise) or by a navigation filter, consumed by guidance.
#
# Frames: every vector is expressed in header.frame_id, an inertial frame
# ("eci": Earth-centred inertial, axes fixed at the launch epoch, Z through the
# north pole, X through the launch meridian at t = 0). One-dimensional and
# planar scenarios use the same frame with the unused components zero.

# stamp: simulation time at which the state is valid (ROS time; /clock when
# use_sim_time is true). frame_id: inertial frame name, "eci" for launch.
std_msgs/Header header

# Monotonic counter of states sent by this publisher (starts at 1). Guidance
# echoes it in GuidanceCommand.state_sequence; lockstep simulation uses it to
# know which cycle a command answers.
uint64 sequence

# Mission elapsed time, s, since lift-off (t = 0 of the scenario).
float64 mission_time

# Position of the vehicle's centre of mass, m, inertial frame.
geometry_msgs/Point position
# Inertial velocity, m/s, inertial frame (not Earth-relative).
geometry_msgs/Vector3 velocity
# Total vehicle mass, kg.
float64 mass

# Attitude for scenarios that model it (has_attitude = true): quaternion that
# rotates body-frame vectors into the inertial frame, ROS order (x, y, z, w),
# Hamilton convention, unit norm. Identity (0, 0, 0, 1) when not modelled.
bool has_attitude
geometry_msgs/Quaternion attitude
# Body angular velocity w.r.t. the inertial frame, rad/s, body frame.
geometry_msgs/Vector3 angular_velocity

# Flight phase / stage index, 0 = first stage (or the only phase).
uint8 phase_index

# Scenario-specific states that do not fit the fields above (e.g. the cart
# position of the inverted pendulum), as parallel arrays. Each name carries its
# unit in brackets, e.g. "cart_position[m]". Empty for launch.
string[] extra_state_names
float64[] extra_state
