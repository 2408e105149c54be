# One leg of a GaitSetpoint, in SI units for the node's robot
# (parameters leg_length_m, body_mass_kg, gravity_mps2). Frame: the
# setpoint's header.frame_id, x forward, y left, z up (REP 103); the biped
# moves in the x-z plane, so every y component is 0.

geometry_msgs/Vector3 force          # N: force of the ground on the body through this leg (zero off the ground)
float64 leg_length                   # m: distance foot to body (hip) while on the ground, else 0
geometry_msgs/Vector3 foot_position  # m: foot (contact point) position; held at the last/next contact while off the ground
bool contact                         # the foot is on the ground
float64 knee_angle                   # rad: knee angle (kneed models; 0 for telescoping legs)
float64 knee_velocity                # rad/s: its time derivative (kneed models; else 0)
float64 knee_moment                  # N m: knee moment (kneed models; else 0)
