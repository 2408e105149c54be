//! The declaration of every parameter of `gaitopt_node`: the one place where
//! a parameter is named, typed, given its default, its range and its docs.
//! Everything else (the struct, `-p` and YAML parsing, the start-up range
//! checks, `get_parameters`, `config/gaitopt_node.yaml` and the README's
//! tables) is generated from it. A parameter added here also needs its use,
//! and any check that involves other parameters (`check.rs`).

use super::declare::declare_parameters;
use super::range::{IntRange, NumRange};

/// Upper bound of `time_limit_s`: one day.
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;
/// Upper bound of `reply_match_timeout_s`.
pub const MAX_REPLY_MATCH_TIMEOUT_S: f64 = 60.0;
/// Upper bound of `threads`, the CLI's `--threads` cap.
pub const MAX_THREADS: u32 = 256;
/// Upper bound of `max_concurrent_solves`.
pub const MAX_CONCURRENT_SOLVES: u32 = 64;
/// Upper bound of `max_intervals` (the spec's own limit).
pub const MAX_INTERVALS: u32 = 2000;
/// Upper bound of `max_starts` (the spec's own limit).
pub const MAX_STARTS: u32 = 256;
/// Upper bound of `max_jobs`.
pub const MAX_JOBS: u32 = 4096;
/// Upper bound of `max_request_bytes`: 16 MiB.
pub const MAX_REQUEST_BYTES: u32 = 16 << 20;
/// Upper bound of `rate_hz`.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Lower bound of `rate_hz`: a setpoint a second. Slower is no stream, and
/// a period of 1e21 s is beyond what the setpoint thread's clock can hold.
pub const MIN_RATE_HZ: f64 = 1.0;
/// Lower bound of a non-zero `time_limit_s`: a shorter limit answers every
/// request `time_limit` before its first iteration.
pub const MIN_TIME_LIMIT_S: f64 = 0.1;
/// Upper bound of `max_library_bytes`: 1 GiB.
pub const MAX_LIBRARY_BYTES: u32 = 1 << 30;
/// Upper bound of `strides`.
pub const MAX_STRIDES: u32 = 100;
/// Upper bound of the `steps` of `library_speeds`.
pub const MAX_LIBRARY_STEPS: u32 = 200;

declare_parameters! {
    section Problem {
        /// Default leg model of requests that leave `model` empty.
        model: String = "telescoping".into();
        /// Default cost model of requests that leave `cost` empty, e.g.
        /// `0.9*work + 0.1*force-power`.
        cost: String = "work".into();
        /// Default structure: `auto` or a primary structure such as
        /// `s1 d s2 d`.
        structure: String = "auto".into();
        /// Default speed V; 0 = none (requests must set it).
        speed: f64 = 0.0;
        /// Default stride length D; 0 = none (requests must set it).
        stride_length: f64 = 0.0;
        /// Default F_max, in body weights.
        max_leg_force: f64 = 3.0;
        /// Default collocation intervals per single stance; at most
        /// `max_intervals`.
        intervals: u32 = 240;
        /// Default starts per structure; at most `max_starts`.
        starts: u32 = 3;
        /// Default seed of the perturbed starts.
        seed: u64 = 0;
        /// TOML defaults of any further `ProblemSpec` field (e.g.
        /// `smoothing = 0.001`), overlaid on the typed defaults above.
        options: String = String::new();
    }
    section Serving {
        /// Solves that may run at once (service and action together); more
        /// are answered `busy` at once.
        max_concurrent_solves: u32 = 2, range IntRange::new(1, MAX_CONCURRENT_SOLVES);
        /// Wall-time limit of one request in seconds, after which it is
        /// cancelled and answered `time_limit`; 0 = none.
        time_limit_s: f64 = 300.0,
            range NumRange::closed(MIN_TIME_LIMIT_S, MAX_TIME_LIMIT_S).unit("s").or_zero();
        /// Worker threads of one solve; 0 = all cores (rayon's shared pool).
        /// `threads × max_concurrent_solves` may be at most 4 × the cores
        /// (at least 16): more threads than that only contend.
        threads: u32 = 0, range IntRange::new(0, MAX_THREADS);
        /// `header.frame_id` of published messages.
        frame_id: String = "world".into();
        /// Seconds per non-dimensional time unit √(l/g), for
        /// `time_from_start` of the knee joint trajectory (1 = publish
        /// non-dimensional time). With a robot leave it at 1: the robot sets
        /// the time unit.
        time_scale_s: f64 = 1.0, range NumRange::above(0.0, 1e6).without_value();
        /// Also publish each successful result on the iceoryx2 shared-memory
        /// service `shm_service` (`gaitopt_shm`, docs/shm.md); a failed
        /// publish is logged, never fatal.
        publish_shm: bool = false;
        /// iceoryx2 service name of `publish_shm`.
        shm_service: String = gaitopt_shm::DEFAULT_SERVICE_NAME.into();
        /// Discover and talk on 127.0.0.1 only (tests; also env
        /// `GAITOPT_LOOPBACK_ONLY=1`).
        loopback_only: bool = false;
        /// Longest wait, in seconds, for a new client's reply reader to be
        /// discovered before its first reply (a service reply, an action
        /// goal's acceptance or result) is sent anyway.
        reply_match_timeout_s: f64 = 2.0,
            range NumRange::closed(0.0, MAX_REPLY_MATCH_TIMEOUT_S).unit("s");
    }
    section Limits {
        /// Largest `intervals` (and effective `double_intervals`) a request
        /// may ask for.
        max_intervals: u32 = 1000, range IntRange::new(4, MAX_INTERVALS);
        /// Largest `starts` (per structure) a request may ask for.
        max_starts: u32 = 16, range IntRange::new(1, MAX_STARTS);
        /// Largest number of solves (distinct structures × starts) of one
        /// request; 48 = `auto`'s 3 structures × 16.
        max_jobs: u32 = 48, range IntRange::new(1, MAX_JOBS);
        /// Largest request in bytes (all its string fields together).
        max_request_bytes: u32 = 65_536, range IntRange::new(1024, MAX_REQUEST_BYTES);
    }
    section Robot {
        /// The robot's leg length l in metres; 0 = no robot. Goes with
        /// `body_mass_kg`: both or neither (one alone is an error). Without
        /// a robot the outputs stay non-dimensional and there is no stream:
        /// `~/setpoint` and `~/cmd_vel` do not exist, `~/load_library`
        /// answers an error, and `optimize_gait` and its action serve as
        /// before.
        leg_length_m: f64 = 0.0, range NumRange::above(0.0, 100.0).unit("m").or_zero();
        /// The robot's body mass m in kilograms; 0 = no robot. Goes with
        /// `leg_length_m`.
        body_mass_kg: f64 = 0.0, range NumRange::above(0.0, 1e5).unit("kg").or_zero();
        /// Gravitational acceleration g.
        gravity_mps2: f64 = 9.81,
            range NumRange::above(0.0, 100.0).unit("m/s²").note(" (9.81 on Earth)");
        /// Gait library of the setpoint stream: a `gaitopt sweep` output
        /// directory or a library cache file, loaded at start-up in the
        /// background; "" = none. A bad one is an error on `/diagnostics`
        /// and in the log, and the node keeps serving (load a good one with
        /// `~/load_library`).
        library: String = String::new();
        /// The directory `~/load_library` may load from: a requested path
        /// is canonicalised (symlinks resolved) and refused unless it lies
        /// inside. "" = `~/load_library` refuses every path (the operator's
        /// own `library` parameter is not restricted).
        library_dir: String = String::new();
        /// Largest gait library in bytes: a cache file, or a sweep
        /// directory's manifest, journal and gait files together. Sizes are
        /// checked before reading, and reads stop at the limit.
        max_library_bytes: u32 = 64 << 20, range IntRange::new(4096, MAX_LIBRARY_BYTES);
        /// `[from, to, steps]`: build the library at start-up, in the
        /// background, at `steps` speeds from `from` to `to` m/s (progress
        /// on `/diagnostics`); empty = none. The problem is the node's
        /// defaults (`model`, `cost`, `structure`, `intervals`, `starts`,
        /// `options`). Contradicts `library`.
        library_speeds: Vec<f64> = Vec::new();
        /// Stride law of the library built from `library_speeds`,
        /// non-dimensional: `[D]` a fixed stride length, `[c, e]` D = c·V^e
        /// (the default is the human-like law of the paper's fig. 5).
        library_stride: Vec<f64> = vec![2.5, 0.6];
        /// Cache file of the library built from `library_speeds`; "" = no
        /// cache. Loaded when valid for exactly these inputs, else (missing,
        /// stale, corrupt) rebuilt with a warning and rewritten.
        library_cache: String = String::new();
        /// Rate of `~/setpoint` (and of the shared-memory setpoints).
        rate_hz: f64 = 500.0, range NumRange::closed(MIN_RATE_HZ, MAX_RATE_HZ).unit("Hz");
        /// Real-time priority of the setpoint thread: 0 = normal
        /// scheduling; 1–99 = SCHED_FIFO at this priority. Needs
        /// CAP_SYS_NICE or an RLIMIT_RTPRIO of at least this; where it is
        /// refused, the log and `/diagnostics` (`scheduling`) say why, and
        /// the stream runs at normal priority.
        setpoint_priority: u32 = 0, range IntRange::new(0, gaitopt_sweep::reference::realtime::MAX_FIFO_PRIORITY);
        /// Largest change of the walking speed, applied stride by stride.
        max_accel_mps2: f64 = 0.5, range NumRange::above(0.0, 100.0).unit("m/s²");
        /// Solve each stride between the library's speeds: a background
        /// worker solves the periodic gait at the commanded speed, warm
        /// from the neighbouring library gaits, and the stream plays it
        /// from the next stride boundary once solved (a blend until then;
        /// `source` of `~/setpoint` says which). Solved gaits are kept in
        /// an LRU cache of 32. Needs a library built by the node
        /// (`library_speeds`) or its cache; false = blends only.
        solve_between_speeds: bool = true;
        /// Wall-time limit of one such solve; past it the blend stays.
        resolve_deadline_s: f64 = 2.0, range NumRange::above(0.0, 60.0).unit("s");
        /// Strides of the optimal transition played between two gaits (a
        /// speed change, walk → run), 1–3: the running gait is held while
        /// it is solved (at most 3 strides), then the transition plays and
        /// the gait it joins (`source` `transition`). A change with no
        /// transition in time falls back to the rate-limited periodic one
        /// (`/diagnostics` counts it). 0 = no transitions. Needs
        /// `solve_between_speeds`.
        transition_strides: u32 = 2, range IntRange::new(0, 3);
        /// Speed at which the stream starts before any `cmd_vel`; 0 = the
        /// library's slowest.
        initial_speed_mps: f64 = 0.0,
            range NumRange::above(0.0, 100.0).unit("m/s").or_zero();
        /// Strides the SI knee `JointTrajectory` spans (with a robot).
        strides: u32 = 1, range IntRange::new(1, MAX_STRIDES);
        /// `header.frame_id` of `~/setpoint`.
        setpoint_frame_id: String = "odom".into();
        /// Also publish every setpoint on the iceoryx2 service
        /// `setpoint_shm_service` (`gaitopt_shm::SetpointMessage`,
        /// docs/shm.md).
        publish_setpoint_shm: bool = false;
        /// iceoryx2 service name of `publish_setpoint_shm` (not the one of
        /// `shm_service`).
        setpoint_shm_service: String = gaitopt_shm::DEFAULT_SETPOINT_SERVICE_NAME.into();
    }
}
