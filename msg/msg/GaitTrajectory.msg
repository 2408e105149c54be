# An energy-optimal periodic gait of the gaitopt point-mass biped.
# All quantities are non-dimensional: leg length, body mass and g are 1
# (speeds in sqrt(g l), lengths in leg lengths, forces in body weights,
# times in sqrt(l/g)). Field for field this is gaitopt's JSON result.

std_msgs/Header header        # stamp: when the solve finished; frame_id: node parameter frame_id

# The problem
string model                  # leg model, e.g. 'telescoping'
string cost_model             # cost model, e.g. 'work'
float64 speed                 # V
float64 stride_length         # D; the period is D/V
float64 period                # T = D/V
string structure              # winning primary structure, e.g. 's1 d s2 d' (the template solved)
string gait_class             # what the gait is by its actual phases: walk, pendular_run, run, grounded_run, skip, gallop, hop, other

# The result
string cost_formulation       # 'exact' (work cost's [P]+- split into slacks, exact at the optimum) or 'smoothed'
float64 cost_smoothing        # epsilon of a smoothed work cost (or Minetti-Alexander's phi blend half-width); 0 when exact
float64 cost                  # cost per stride as minimised, without regularization: equals metabolic_cost when exact
float64 metabolic_cost        # exact, unsmoothed cost per stride of the chosen cost model (b1 W+ + b2 W- for the work cost): quote this one
float64 objective             # the solver's objective per stride: cost + the control-smoothing regularization
float64 positive_work         # unsmoothed positive muscle work per stride, W+
float64 negative_work         # unsmoothed negative muscle work per stride, W- (reported positive)
float64 cost_of_transport     # metabolic_cost / D (exact cost per distance)
float64 peak_leg_force        # largest leg force over the stride
GaitPhase[] phases            # phases in stride order
float64[] foot_positions      # [x_c1, x_c2], with x(0) = 0

# Samples at the collocation nodes (and along flight arcs). t is strictly
# increasing: a phase boundary, which gaitopt's JSON lists twice (left and
# right limit), appears once here, as its right limit (the new phase's value).
float64[] t
float64[] x                   # body horizontal position
float64[] y                   # body height
float64[] vx
float64[] vy
float64[] leg_force_1         # compressive force of leg 1, 0 off the ground
float64[] leg_force_2
float64[] leg_length_1        # length of leg 1 on the ground, else 0
float64[] leg_length_2
float64[] knee_moment_1       # kneed models only, else empty
float64[] knee_moment_2
float64[] knee_angle_1        # kneed models only, else empty
float64[] knee_angle_2

# The solver
string solver_status          # 'converged' or 'acceptable'
uint32 iterations             # interior-point iterations of the winning start
float64 solve_time_s          # wall time of the whole search
