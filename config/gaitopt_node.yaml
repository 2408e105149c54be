# Parameters of gaitopt_node (ROS 2 params-file form). Start with
#   gaitopt_node --ros-args --params-file config/gaitopt_node.yaml [-p name:=value]
# All problem quantities are non-dimensional (leg length, body mass, g = 1).
gaitopt:
  ros__parameters:
    # Defaults of requests whose typed field is unset ("" or 0).
    model: telescoping          # leg model
    cost: work                  # cost model
    structure: auto             # "auto" or a primary structure such as "s1 d s2 d"
    speed: 0.0                  # V; 0.0 = no default, requests must set it
    stride_length: 0.0          # D; 0.0 = no default, requests must set it
    max_leg_force: 3.0          # F_max, body weights
    intervals: 240              # collocation intervals per single stance, [4, 2000]
    starts: 3                   # starts per structure, [1, 256]
    seed: 0                     # seed of the perturbed starts
    options: ""                 # TOML defaults of any other ProblemSpec field, e.g. "smoothing = 0.001"

    # Serving
    max_concurrent_solves: 2    # solves at once (service + action); more are answered "busy"
    time_limit_s: 300.0         # wall-time limit per request, s, [0, 86400]; then status "time_limit"; 0 = none
    threads: 0                  # worker threads per solve, [0, 256]; 0 = all cores
    frame_id: world             # header.frame_id of published messages
    time_scale_s: 1.0           # seconds per time unit sqrt(l/g) in the knee JointTrajectory
    publish_shm: false          # also publish every gait on iceoryx2 shared memory (docs/shm.md)
    shm_service: gaitopt/optimal_gait  # iceoryx2 service name of publish_shm
    loopback_only: false        # talk on 127.0.0.1 only (tests); env GAITOPT_LOOPBACK_ONLY=1 too
    reply_match_timeout_s: 2.0  # max wait for a new client's reply reader before its first reply, s, [0, 60]

    # Limits per request (a request over one is answered "invalid_request"
    # naming the limit). Defaults sized for a 2-core robot computer.
    max_intervals: 1000         # largest intervals (and double_intervals), [4, 2000]
    max_starts: 16              # largest starts per structure, [1, 256]
    max_jobs: 48                # largest structures x starts per request, [1, 4096]
    max_request_bytes: 65536    # largest request (all strings together), bytes, [1024, 16 MiB]

    # The robot and its setpoint stream (README "Setpoints for a robot").
    # Without a robot (leg_length_m and body_mass_kg 0) every output stays
    # non-dimensional and there is no setpoint stream; a library source or
    # publish_setpoint_shm without one is a start-up warning.
    leg_length_m: 0.0           # leg length l, m; 0 = no robot (goes with body_mass_kg)
    body_mass_kg: 0.0           # body mass m, kg; 0 = no robot
    gravity_mps2: 9.81          # g, m/s^2
    library: ""                 # gait library: a `gaitopt sweep` output dir or a library cache file; "" = none
    library_speeds: []          # [from, to, steps] m/s: build the library at start-up (progress on /diagnostics); [] = none
    library_stride: [2.5, 0.6] # stride law of library_speeds (non-dim): [D] fixed, [c, e] D = c V^e (fig. 5's human-like law)
    library_cache: ""           # cache file of the library built from library_speeds; "" = none
    rate_hz: 500.0              # rate of ~/setpoint (and shm setpoints), Hz, (0, 1000]
    max_accel_mps2: 0.5         # largest speed change, m/s^2, applied stride by stride
    initial_speed_mps: 0.0      # speed before any cmd_vel, m/s; 0 = the library's slowest
    strides: 1                  # strides spanned by the knee JointTrajectory (with a robot), [1, 100]
    setpoint_frame_id: odom     # header.frame_id of ~/setpoint
    publish_setpoint_shm: false # also publish every setpoint on iceoryx2 shared memory (docs/shm.md)
    setpoint_shm_service: gaitopt/setpoint  # iceoryx2 service name of publish_setpoint_shm
