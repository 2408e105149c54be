//! Rust mirrors of the ROS 2 interfaces of `msg/` (package `gaitopt_msgs`)
//! and of the standard messages the node publishes.
//!
//! CDR has no field names: serde serialises the fields in declaration order,
//! so every struct here lists its fields exactly in the order of its `.msg`,
//! `.srv` or `.action` file. The ROS type names are attached where the
//! endpoints are created ([`crate::node`]), from
//! `MessageTypeName`/`ServiceTypeName`/`ActionTypeName`.

use ros2_client::Message;
use serde::{Deserialize, Serialize};

/// ROS package of the gaitopt interfaces.
pub const PACKAGE: &str = "gaitopt_msgs";

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds since the Unix epoch.
    pub sec: i32,
    /// Nanoseconds, [0, 1e9).
    pub nanosec: u32,
}

impl Time {
    /// The current system time.
    pub fn now() -> Self {
        let d = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Time {
            sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
            nanosec: d.subsec_nanos(),
        }
    }
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RosDuration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, [0, 1e9).
    pub nanosec: u32,
}

impl RosDuration {
    /// A non-negative duration in seconds (negative or NaN inputs give 0),
    /// rounded to the nearest nanosecond.
    pub fn from_secs_f64(s: f64) -> Self {
        let ns = if s.is_finite() && s > 0.0 {
            (s * 1e9).round().min(i32::MAX as f64 * 1e9) as i64
        } else {
            0
        };
        RosDuration {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Total nanoseconds.
    pub fn as_nanos(&self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Coordinate frame.
    pub frame_id: String,
}

/// `gaitopt_msgs/msg/GaitPhase`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GaitPhase {
    /// `s1`, `s2`, `d` or `f`.
    pub kind: String,
    /// Start time within the stride.
    pub start: f64,
    /// Duration.
    pub duration: f64,
}

/// `gaitopt_msgs/msg/GaitTrajectory`: one optimal gait (see the `.msg` for units).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GaitTrajectory {
    /// Stamp (solve end) and frame.
    pub header: Header,
    /// Leg model.
    pub model: String,
    /// Cost model.
    pub cost_model: String,
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T = D/V.
    pub period: f64,
    /// Winning structure.
    pub structure: String,
    /// Gait class by the actual phases (walk, pendular_run, run, grounded_run, skip, gallop, hop, other).
    pub gait_class: String,
    /// `exact` or `smoothed`.
    pub cost_formulation: String,
    /// ε of a smoothed cost; 0 when exact.
    pub cost_smoothing: f64,
    /// Cost per stride as minimised (without the regularization): equals
    /// `metabolic_cost` when exact.
    pub cost: f64,
    /// Exact, unsmoothed cost per stride (b1 W⁺ + b2 W⁻ for the work cost).
    pub metabolic_cost: f64,
    /// The solver's objective: `cost` + regularization.
    pub objective: f64,
    /// W⁺ per stride.
    pub positive_work: f64,
    /// W⁻ per stride (positive).
    pub negative_work: f64,
    /// metabolic_cost / D.
    pub cost_of_transport: f64,
    /// Largest leg force.
    pub peak_leg_force: f64,
    /// Phases in stride order.
    pub phases: Vec<GaitPhase>,
    /// `[x_c1, x_c2]`.
    pub foot_positions: Vec<f64>,
    /// Sample times, strictly increasing.
    pub t: Vec<f64>,
    /// Body x.
    pub x: Vec<f64>,
    /// Body y.
    pub y: Vec<f64>,
    /// Body vx.
    pub vx: Vec<f64>,
    /// Body vy.
    pub vy: Vec<f64>,
    /// Leg 1 force.
    pub leg_force_1: Vec<f64>,
    /// Leg 2 force.
    pub leg_force_2: Vec<f64>,
    /// Leg 1 length (0 off the ground).
    pub leg_length_1: Vec<f64>,
    /// Leg 2 length (0 off the ground).
    pub leg_length_2: Vec<f64>,
    /// Knee moment of leg 1 (kneed models), else empty.
    pub knee_moment_1: Vec<f64>,
    /// Knee moment of leg 2 (kneed models), else empty.
    pub knee_moment_2: Vec<f64>,
    /// Knee angle of leg 1 (kneed models), else empty.
    pub knee_angle_1: Vec<f64>,
    /// Knee angle of leg 2 (kneed models), else empty.
    pub knee_angle_2: Vec<f64>,
    /// `converged` or `acceptable`.
    pub solver_status: String,
    /// Interior-point iterations of the winning start.
    pub iterations: u32,
    /// Wall time of the whole search.
    pub solve_time_s: f64,
}
impl Message for GaitTrajectory {}

/// The request of `gaitopt_msgs/srv/OptimizeGait`, also the action's goal.
///
/// "Unset" typed fields (empty string, 0) take the node's default parameter of
/// the same name; `options` (TOML) is applied last.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OptimizeGaitRequest {
    /// Leg model; "" = default.
    pub model: String,
    /// Cost model; "" = default.
    pub cost: String,
    /// V; 0 = default.
    pub speed: f64,
    /// D; 0 = default.
    pub stride_length: f64,
    /// F_max; 0 = default.
    pub max_leg_force: f64,
    /// `auto` or a structure; "" = default.
    pub structure: String,
    /// Intervals per single stance; 0 = default.
    pub intervals: u32,
    /// Starts per structure; 0 = default.
    pub starts: u32,
    /// Seed; 0 = default.
    pub seed: u64,
    /// TOML table of further `ProblemSpec` fields.
    pub options: String,
}
impl Message for OptimizeGaitRequest {}

/// The response of `gaitopt_msgs/srv/OptimizeGait`, also the action's result.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OptimizeGaitResponse {
    /// Whether `trajectory` holds a gait.
    pub success: bool,
    /// Status word (see the `.srv`).
    pub status: String,
    /// Human-readable explanation.
    pub message: String,
    /// The gait, default unless `success`.
    pub trajectory: GaitTrajectory,
}
impl Message for OptimizeGaitResponse {}

impl OptimizeGaitResponse {
    /// A failure response.
    /// The message is cut to [`crate::request::MAX_MESSAGE_BYTES`]
    /// (an error may echo a long bad value).
    pub fn failure(status: &str, message: impl Into<String>) -> Self {
        OptimizeGaitResponse {
            success: false,
            status: status.to_string(),
            message: crate::request::truncate_message(
                &message.into(),
                crate::request::MAX_MESSAGE_BYTES,
            ),
            trajectory: GaitTrajectory::default(),
        }
    }
}

/// The feedback of `gaitopt_msgs/action/OptimizeGait`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OptimizeGaitFeedback {
    /// Solves finished so far.
    pub starts_finished: u32,
    /// Solves in this search.
    pub starts_total: u32,
    /// Best successful cost so far, NaN if none yet.
    pub best_cost: f64,
    /// Structure of the best so far, else of the last finished start.
    pub current_structure: String,
}
impl Message for OptimizeGaitFeedback {}

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Joint positions (knee angles, rad).
    pub positions: Vec<f64>,
    /// Joint velocities (knee angular velocities, rad/s, with a robot; else empty).
    pub velocities: Vec<f64>,
    /// Joint accelerations (empty here).
    pub accelerations: Vec<f64>,
    /// Joint efforts (knee moments: N·m with a robot, else non-dimensional).
    pub effort: Vec<f64>,
    /// Time since the trajectory start.
    pub time_from_start: RosDuration,
}

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Stamp and frame.
    pub header: Header,
    /// Joint names, in the order of every point's arrays.
    pub joint_names: Vec<String>,
    /// Points with strictly increasing `time_from_start`.
    pub points: Vec<JointTrajectoryPoint>,
}
impl Message for JointTrajectory {}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x (forward).
    pub x: f64,
    /// y (left).
    pub y: f64,
    /// z (up).
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Vector3 {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
}

/// `geometry_msgs/Twist`, the message of `~/cmd_vel`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s; `linear.x` is the commanded walking speed.
    pub linear: Vector3,
    /// Angular velocity, rad/s (ignored: the biped walks straight).
    pub angular: Vector3,
}
impl Message for Twist {}

/// `gaitopt_msgs/msg/LegSetpoint` (SI, z up; see the `.msg`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LegSetpoint {
    /// Ground force on the body through this leg, N.
    pub force: Vector3,
    /// Leg length on the ground, m (0 off the ground).
    pub leg_length: f64,
    /// Foot position, m.
    pub foot_position: Vector3,
    /// Foot on the ground.
    pub contact: bool,
    /// Knee angle, rad (kneed models).
    pub knee_angle: f64,
    /// Knee angular velocity, rad/s (kneed models).
    pub knee_velocity: f64,
    /// Knee moment, N·m (kneed models).
    pub knee_moment: f64,
}

/// `gaitopt_msgs/msg/GaitSetpoint`: one sample of the setpoint stream
/// (SI, z up; see the `.msg`). `legs` is a fixed-size array (`LegSetpoint[2]`),
/// which CDR writes without a length, as serde writes a Rust array.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GaitSetpoint {
    /// Stamp (system time at computation) and `setpoint_frame_id`.
    pub header: Header,
    /// Stride counter, +1 per stride boundary.
    pub stride_index: u64,
    /// Normalised phase in [0, 1).
    pub phase: f64,
    /// Gait class of the stride being played.
    pub gait_class: String,
    /// `library`, `solved` or `blend` ([`gaitopt_sweep::reference::Source`]).
    pub source: String,
    /// Whether the legs are kneed.
    pub kneed: bool,
    /// Last speed command (clamped), m/s.
    pub commanded_speed: f64,
    /// Speed of the stride being played, m/s.
    pub actual_speed: f64,
    /// Stride length D of the stride being played, m.
    pub stride_length: f64,
    /// Stride period T = D/V of the stride being played, s.
    pub stride_period: f64,
    /// COM position, m.
    pub com_position: Vector3,
    /// COM velocity, m/s.
    pub com_velocity: Vector3,
    /// COM acceleration, m/s².
    pub com_acceleration: Vector3,
    /// Legs 1 and 2.
    pub legs: [LegSetpoint; 2],
}
impl Message for GaitSetpoint {}

/// The request of `gaitopt_msgs/srv/LoadLibrary`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadLibraryRequest {
    /// A sweep output directory or a library cache file.
    pub path: String,
}
impl Message for LoadLibraryRequest {}

/// The response of `gaitopt_msgs/srv/LoadLibrary`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadLibraryResponse {
    /// Whether the library was loaded.
    pub success: bool,
    /// What went wrong, or a summary.
    pub message: String,
    /// Gaits in the loaded library.
    pub gaits: u32,
    /// Slowest speed of the library, m/s.
    pub min_speed: f64,
    /// Fastest speed of the library, m/s.
    pub max_speed: f64,
}
impl Message for LoadLibraryResponse {}

impl LoadLibraryResponse {
    /// A failure response (message cut as [`OptimizeGaitResponse::failure`]'s).
    pub fn failure(message: impl Into<String>) -> Self {
        LoadLibraryResponse {
            success: false,
            message: crate::request::truncate_message(
                &message.into(),
                crate::request::MAX_MESSAGE_BYTES,
            ),
            ..Default::default()
        }
    }
}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], `WARN`, `ERROR` or `STALE`.
    pub level: u8,
    /// Component name, e.g. `gaitopt: gait library`.
    pub name: String,
    /// Human-readable state.
    pub message: String,
    /// Hardware id (the node's full name).
    pub hardware_id: String,
    /// Details as key–value pairs.
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    /// Level OK.
    pub const OK: u8 = 0;
    /// Level WARN.
    pub const WARN: u8 = 1;
    /// Level ERROR.
    pub const ERROR: u8 = 2;
    /// Level STALE.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray`, the message of `/diagnostics`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: Header,
    /// Statuses.
    pub status: Vec<DiagnosticStatus>,
}
impl Message for DiagnosticArray {}
