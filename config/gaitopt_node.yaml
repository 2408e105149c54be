# Parameters of gaitopt_node (ROS 2 params-file form), every one at its
# default. Generated from crates/ros/src/params/table.rs; do not edit:
#   gaitopt_node --print-params-yaml > config/gaitopt_node.yaml
# Start the node with
#   gaitopt_node --ros-args --params-file config/gaitopt_node.yaml [-p name:=value]
gaitopt:
  ros__parameters:

    # == Problem defaults. Defaults of requests whose typed field is unset
    # (`""` or 0). All problem quantities are non-dimensional (leg length,
    # body mass, g = 1).

    # Default leg model of requests that leave `model` empty.
    model: telescoping

    # Default cost model of requests that leave `cost` empty, e.g.
    # `0.9*work + 0.1*force-power`.
    cost: work

    # Default structure: `auto` or a primary structure such as `s1 d s2 d`.
    structure: auto

    # Default speed V; 0 = none (requests must set it).
    speed: 0.0

    # Default stride length D; 0 = none (requests must set it).
    stride_length: 0.0

    # Default F_max, in body weights.
    max_leg_force: 3.0

    # Default collocation intervals per single stance; at most
    # `max_intervals`.
    intervals: 240

    # Default starts per structure; at most `max_starts`.
    starts: 3

    # Default seed of the perturbed starts.
    seed: 0

    # TOML defaults of any further `ProblemSpec` field (e.g.
    # `smoothing = 0.001`), overlaid on the typed defaults above.
    options: ""

    # == Serving. How requests are served.

    # Solves that may run at once (service and action together); more are
    # answered `busy` at once. Range: [1, 64].
    max_concurrent_solves: 2

    # Wall-time limit of one request in seconds, after which it is cancelled
    # and answered `time_limit`; 0 = none. Range: [0.1, 86400] s, or 0 for
    # none.
    time_limit_s: 300.0

    # Worker threads of one solve; 0 = all cores (rayon's shared pool).
    # `threads × max_concurrent_solves` may be at most 4 × the cores (at least
    # 16): more threads than that only contend. Range: [0, 256].
    threads: 0

    # `header.frame_id` of published messages.
    frame_id: world

    # Seconds per non-dimensional time unit √(l/g), for `time_from_start` of
    # the knee joint trajectory (1 = publish non-dimensional time). With a
    # robot leave it at 1: the robot sets the time unit. Range: (0, 1e6].
    time_scale_s: 1.0

    # Also publish each successful result on the iceoryx2 shared-memory
    # service `shm_service` (`gaitopt_shm`, docs/shm.md); a failed publish is
    # logged, never fatal.
    publish_shm: false

    # iceoryx2 service name of `publish_shm`.
    shm_service: gaitopt/optimal_gait

    # Discover and talk on 127.0.0.1 only (tests; also env
    # `GAITOPT_LOOPBACK_ONLY=1`).
    loopback_only: false

    # Longest wait, in seconds, for a new client's reply reader to be
    # discovered before its first reply (a service reply, an action goal's
    # acceptance or result) is sent anyway. Range: [0, 60] s.
    reply_match_timeout_s: 2.0

    # == Limits per request. A request over a limit is answered
    # `invalid_request` naming the limit and its parameter. The defaults are
    # sized for a 2-core robot computer.

    # Largest `intervals` (and effective `double_intervals`) a request may ask
    # for. Range: [4, 2000].
    max_intervals: 1000

    # Largest `starts` (per structure) a request may ask for. Range: [1, 256].
    max_starts: 16

    # Largest number of solves (distinct structures × starts) of one request;
    # 48 = `auto`'s 3 structures × 16. Range: [1, 4096].
    max_jobs: 48

    # Largest request in bytes (all its string fields together). Range:
    # [1024, 16777216].
    max_request_bytes: 65536

    # == The robot and its setpoint stream. Without a robot (`leg_length_m`
    # and `body_mass_kg` 0) every output stays non-dimensional and there is no
    # setpoint stream; a library source or `publish_setpoint_shm` without one
    # is a start-up warning.

    # The robot's leg length l in metres; 0 = no robot. Goes with
    # `body_mass_kg`: both or neither (one alone is an error). Without a robot
    # the outputs stay non-dimensional and there is no stream: `~/setpoint`
    # and `~/cmd_vel` do not exist, `~/load_library` answers an error, and
    # `optimize_gait` and its action serve as before. Range: (0, 100] m, or 0
    # for none.
    leg_length_m: 0.0

    # The robot's body mass m in kilograms; 0 = no robot. Goes with
    # `leg_length_m`. Range: (0, 100000] kg, or 0 for none.
    body_mass_kg: 0.0

    # Gravitational acceleration g. Range: (0, 100] m/s² (9.81 on Earth).
    gravity_mps2: 9.81

    # Gait library of the setpoint stream: a `gaitopt sweep` output directory
    # or a library cache file, loaded at start-up in the background; "" =
    # none. A bad one is an error on `/diagnostics` and in the log, and the
    # node keeps serving (load a good one with `~/load_library`).
    library: ""

    # The directory `~/load_library` may load from: a requested path is
    # canonicalised (symlinks resolved) and refused unless it lies inside. ""
    # = `~/load_library` refuses every path (the operator's own `library`
    # parameter is not restricted).
    library_dir: ""

    # Largest gait library in bytes: a cache file, or a sweep directory's
    # manifest, journal and gait files together. Sizes are checked before
    # reading, and reads stop at the limit. Range: [4096, 1073741824].
    max_library_bytes: 67108864

    # `[from, to, steps]`: build the library at start-up, in the background,
    # at `steps` speeds from `from` to `to` m/s (progress on `/diagnostics`);
    # empty = none. The problem is the node's defaults (`model`, `cost`,
    # `structure`, `intervals`, `starts`, `options`). Contradicts `library`.
    library_speeds: []

    # Stride law of the library built from `library_speeds`, non-dimensional:
    # `[D]` a fixed stride length, `[c, e]` D = c·V^e (the default is the
    # human-like law of the paper's fig. 5).
    library_stride: [2.5, 0.6]

    # Cache file of the library built from `library_speeds`; "" = no cache.
    # Loaded when valid for exactly these inputs, else (missing, stale,
    # corrupt) rebuilt with a warning and rewritten.
    library_cache: ""

    # Rate of `~/setpoint` (and of the shared-memory setpoints). Range:
    # [1, 1000] Hz.
    rate_hz: 500.0

    # Real-time priority of the setpoint thread: 0 = normal scheduling; 1–99 =
    # SCHED_FIFO at this priority. Needs CAP_SYS_NICE or an RLIMIT_RTPRIO of
    # at least this; where it is refused, the log and `/diagnostics`
    # (`scheduling`) say why, and the stream runs at normal priority. Range:
    # [0, 99].
    setpoint_priority: 0

    # Largest change of the walking speed, applied stride by stride. Range:
    # (0, 100] m/s².
    max_accel_mps2: 0.5

    # Solve each stride between the library's speeds: a background worker
    # solves the periodic gait at the commanded speed, warm from the
    # neighbouring library gaits, and the stream plays it from the next stride
    # boundary once solved (a blend until then; `source` of `~/setpoint` says
    # which). Solved gaits are kept in an LRU cache of 32. Needs a library
    # built by the node (`library_speeds`) or its cache; false = blends only.
    solve_between_speeds: true

    # Wall-time limit of one such solve; past it the blend stays. Range:
    # (0, 60] s.
    resolve_deadline_s: 2.0

    # Strides of the optimal transition played between two gaits (a speed
    # change, walk → run), 1–3: the running gait is held while it is solved
    # (at most 3 strides), then the transition plays and the gait it joins
    # (`source` `transition`). A change with no transition in time falls back
    # to the rate-limited periodic one (`/diagnostics` counts it). 0 = no
    # transitions. Needs `solve_between_speeds`. Range: [0, 3].
    transition_strides: 2

    # Speed at which the stream starts before any `cmd_vel`; 0 = the library's
    # slowest. Range: (0, 100] m/s, or 0 for none.
    initial_speed_mps: 0.0

    # Strides the SI knee `JointTrajectory` spans (with a robot). Range:
    # [1, 100].
    strides: 1

    # `header.frame_id` of `~/setpoint`.
    setpoint_frame_id: odom

    # Also publish every setpoint on the iceoryx2 service
    # `setpoint_shm_service` (`gaitopt_shm::SetpointMessage`, docs/shm.md).
    publish_setpoint_shm: false

    # iceoryx2 service name of `publish_setpoint_shm` (not the one of
    # `shm_service`).
    setpoint_shm_service: gaitopt/setpoint
