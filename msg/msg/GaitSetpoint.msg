# One setpoint of the continuous reference stream of gaitopt_node
# (topic ~/setpoint, published at parameter rate_hz with sensor-data QoS:
# best effort, volatile, keep last 1). SI units for the node's robot
# (leg_length_m, body_mass_kg, gravity_mps2); x forward, y left, z up
# (REP 103); the biped moves in the x-z plane (y components are 0).

std_msgs/Header header         # stamp: the node's clock (system time) when computed; frame_id: parameter setpoint_frame_id (default odom)
uint64 stride_index            # 0, 1, 2, ...: +1 at every stride boundary
float64 phase                  # normalised phase within the stride, [0, 1)
string gait_class              # gait class of this stride by its actual phases: walk, pendular_run, run, grounded_run, skip, gallop, hop, other
string source                  # what this stride is: library (a library gait), solved (the periodic gait solved at this speed between library speeds), blend (two library gaits blended while that solve runs: not a solution of the dynamics), transition (a stride of the optimal transition from one gait to the next)
bool kneed                     # the legs are kneed (knee fields hold data)
float64 commanded_speed        # m/s: the last speed command (cmd_vel linear.x, clamped to the library's range)
float64 actual_speed           # m/s: the speed of the stride being played (rate-limited by max_accel_mps2, changed stride by stride)
float64 stride_length          # m: D of the stride being played
float64 stride_period          # s: T = D / V of the stride being played
geometry_msgs/Vector3 com_position      # m: body (centre of mass) position; x accumulates over strides
geometry_msgs/Vector3 com_velocity      # m/s
geometry_msgs/Vector3 com_acceleration  # m/s^2 (gravity included: the net force / m)
LegSetpoint[2] legs            # legs 1 and 2 (the paper's leg numbering)
