//! The node's parameters: `config/gaitopt_node.yaml` in the standard
//! `node_name: ros__parameters:` form, `--params-file` files and `-p`
//! overrides, resolved once at start-up.

use super::args::RosArgs;
use ros2_client::ParameterValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Every parameter of `gaitopt_node`, with its default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NodeParams {
    /// Default leg model of requests that leave `model` empty.
    pub model: String,
    /// Default cost model.
    pub cost: String,
    /// Default structure (`auto` or e.g. `s1 d s2 d`).
    pub structure: String,
    /// Default speed V; 0 = none (requests must give one).
    pub speed: f64,
    /// Default stride length D; 0 = none (requests must give one).
    pub stride_length: f64,
    /// Default F_max.
    pub max_leg_force: f64,
    /// Default intervals per single stance.
    pub intervals: u32,
    /// Default starts per structure.
    pub starts: u32,
    /// Default seed.
    pub seed: u64,
    /// TOML with defaults of any further `ProblemSpec` field (e.g. `smoothing = 0.001`).
    pub options: String,
    /// Solves that may run at once (service and action together); more are answered `busy`.
    pub max_concurrent_solves: u32,
    /// Wall-time limit of one request in seconds, after which it is cancelled
    /// and answered `time_limit`; 0 = none.
    pub time_limit_s: f64,
    /// Worker threads of one solve; 0 = all cores (rayon's shared pool).
    pub threads: u32,
    /// `header.frame_id` of published messages.
    pub frame_id: String,
    /// Seconds per non-dimensional time unit √(l/g), for `time_from_start` of
    /// the knee joint trajectory (1 = publish non-dimensional time).
    pub time_scale_s: f64,
    /// Also publish each successful result on the iceoryx2 shared-memory
    /// service `shm_service` (`gaitopt_shm`, docs/shm.md).
    pub publish_shm: bool,
    /// iceoryx2 service name of `publish_shm`.
    pub shm_service: String,
    /// Discover and talk on 127.0.0.1 only (tests; also env `GAITOPT_LOOPBACK_ONLY=1`).
    pub loopback_only: bool,
    /// Longest wait, in seconds, for a new client's reply reader to be
    /// discovered before its first reply is sent (see the README's notes on
    /// the first-call latency).
    pub reply_match_timeout_s: f64,
    /// Largest `intervals` (and effective `double_intervals`) a request may ask for.
    pub max_intervals: u32,
    /// Largest `starts` (per structure) a request may ask for.
    pub max_starts: u32,
    /// Largest number of solves (distinct structures × starts) of one request.
    pub max_jobs: u32,
    /// Largest request in bytes (all string fields together).
    pub max_request_bytes: u32,

    // --- The robot and its setpoint stream (issue 9; README "Setpoints for a robot") ---
    /// The robot's leg length l in metres; 0 = no robot (everything stays
    /// non-dimensional and there is no setpoint stream). Goes with `body_mass_kg`.
    pub leg_length_m: f64,
    /// The robot's body mass m in kilograms; 0 = no robot. Goes with `leg_length_m`.
    pub body_mass_kg: f64,
    /// Gravitational acceleration g in m/s².
    pub gravity_mps2: f64,
    /// Gait library of the setpoint stream: a `gaitopt sweep` output
    /// directory or a library cache file; "" = none (see `library_speeds`).
    pub library: String,
    /// `[from, to, steps]`: build the library at start-up, in the background,
    /// at `steps` speeds from `from` to `to` m/s (progress on `/diagnostics`);
    /// empty = none. The problem is the node's defaults (`model`, `cost`,
    /// `intervals`, `starts`, `options`, …).
    pub library_speeds: Vec<f64>,
    /// Stride law of the library built from `library_speeds`, non-dimensional:
    /// `[D]` a fixed stride length, `[c, e]` D = c·V^e (default `[2.5, 0.6]`,
    /// the human-like law of the paper's fig. 5).
    pub library_stride: Vec<f64>,
    /// Cache file of the library built from `library_speeds`; "" = no cache.
    /// A stale or corrupt cache is rebuilt, never trusted.
    pub library_cache: String,
    /// Rate of `~/setpoint` (and of the shared-memory setpoints), Hz.
    pub rate_hz: f64,
    /// Largest change of the walking speed, m/s², applied stride by stride.
    pub max_accel_mps2: f64,
    /// Speed, m/s, at which the stream starts before any `cmd_vel`; 0 = the
    /// library's slowest speed.
    pub initial_speed_mps: f64,
    /// Strides the knee `JointTrajectory` spans (with a robot).
    pub strides: u32,
    /// `header.frame_id` of `~/setpoint`.
    pub setpoint_frame_id: String,
    /// Also publish every setpoint on the iceoryx2 service
    /// `setpoint_shm_service` (`gaitopt_shm::SetpointMessage`, docs/shm.md).
    pub publish_setpoint_shm: bool,
    /// iceoryx2 service name of `publish_setpoint_shm`.
    pub setpoint_shm_service: String,
}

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
/// Upper bound of `strides`.
pub const MAX_STRIDES: u32 = 100;
/// Upper bound of the `steps` of `library_speeds`.
pub const MAX_LIBRARY_STEPS: u32 = 200;

impl Default for NodeParams {
    fn default() -> Self {
        NodeParams {
            model: "telescoping".into(),
            cost: "work".into(),
            structure: "auto".into(),
            speed: 0.0,
            stride_length: 0.0,
            max_leg_force: 3.0,
            intervals: 240,
            starts: 3,
            seed: 0,
            options: String::new(),
            max_concurrent_solves: 2,
            time_limit_s: 300.0,
            threads: 0,
            frame_id: "world".into(),
            time_scale_s: 1.0,
            publish_shm: false,
            shm_service: gaitopt_shm::DEFAULT_SERVICE_NAME.into(),
            loopback_only: false,
            reply_match_timeout_s: 2.0,
            max_intervals: 1000,
            max_starts: 16,
            max_jobs: 48,
            max_request_bytes: 65_536,
            leg_length_m: 0.0,
            body_mass_kg: 0.0,
            gravity_mps2: 9.81,
            library: String::new(),
            library_speeds: Vec::new(),
            library_stride: vec![2.5, 0.6],
            library_cache: String::new(),
            rate_hz: 500.0,
            max_accel_mps2: 0.5,
            initial_speed_mps: 0.0,
            strides: 1,
            setpoint_frame_id: "odom".into(),
            publish_setpoint_shm: false,
            setpoint_shm_service: gaitopt_shm::DEFAULT_SETPOINT_SERVICE_NAME.into(),
        }
    }
}

/// Parameter names, as the YAML and `-p` spell them.
pub const PARAMETER_NAMES: &[&str] = &[
    "model",
    "cost",
    "structure",
    "speed",
    "stride_length",
    "max_leg_force",
    "intervals",
    "starts",
    "seed",
    "options",
    "max_concurrent_solves",
    "time_limit_s",
    "threads",
    "frame_id",
    "time_scale_s",
    "publish_shm",
    "shm_service",
    "loopback_only",
    "reply_match_timeout_s",
    "max_intervals",
    "max_starts",
    "max_jobs",
    "max_request_bytes",
    "leg_length_m",
    "body_mass_kg",
    "gravity_mps2",
    "library",
    "library_speeds",
    "library_stride",
    "library_cache",
    "rate_hz",
    "max_accel_mps2",
    "initial_speed_mps",
    "strides",
    "setpoint_frame_id",
    "publish_setpoint_shm",
    "setpoint_shm_service",
];

/// A parameter file or value that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// The file could not be read.
    #[error("cannot read parameter file `{path}`: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not YAML of the `node: ros__parameters:` form.
    #[error("parameter file `{path}`: {message}")]
    File {
        /// The path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter has the wrong type or an impossible value.
    #[error("parameter `{name}`: {message}")]
    Value {
        /// The parameter.
        name: String,
        /// What is wrong.
        message: String,
    },
}

fn flatten(prefix: &str, v: &serde_yaml::Value, out: &mut Vec<(String, serde_yaml::Value)>) {
    match v {
        serde_yaml::Value::Mapping(m) => {
            for (k, v) in m {
                let k = match k {
                    serde_yaml::Value::String(s) => s.clone(),
                    other => serde_yaml::to_string(other)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                };
                let name = if prefix.is_empty() {
                    k
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

/// Whether a params-file key (`/**`, `gaitopt`, `/ns/gaitopt`, `/**/gaitopt`)
/// addresses the node `full_name` (`/ns/name`).
pub fn key_matches_node(key: &str, full_name: &str) -> bool {
    let key = key.trim();
    let base = full_name.rsplit('/').next().unwrap_or(full_name);
    key == "/**"
        || key == "**"
        || key == base
        || key == full_name
        || key.trim_start_matches('/') == full_name.trim_start_matches('/')
        || key
            .strip_prefix("/**/")
            .is_some_and(|rest| rest == base || full_name.ends_with(&format!("/{rest}")))
}

/// The parameters of node `full_name` in the YAML text of a params file,
/// flattened (`a: {b: 1}` → `a.b`), in file order.
pub fn params_from_yaml(
    text: &str,
    full_name: &str,
    origin: &str,
) -> Result<Vec<(String, serde_yaml::Value)>, ParamError> {
    let file_err = |message: String| ParamError::File {
        path: origin.to_string(),
        message,
    };
    let doc: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| file_err(e.to_string()))?;
    let mut out = Vec::new();
    let serde_yaml::Value::Mapping(top) = doc else {
        if doc.is_null() {
            return Ok(out);
        }
        return Err(file_err(
            "expected a mapping `node_name: {ros__parameters: {...}}`".into(),
        ));
    };
    for (k, v) in &top {
        let Some(key) = k.as_str() else { continue };
        if !key_matches_node(key, full_name) {
            continue;
        }
        let Some(params) = v.get("ros__parameters") else {
            return Err(file_err(format!(
                "section `{key}` has no `ros__parameters` mapping"
            )));
        };
        flatten("", params, &mut out);
    }
    Ok(out)
}

impl NodeParams {
    /// Resolve the parameters: defaults, then every `--params-file` in order,
    /// then every `-p`. Unknown names are returned as warnings (ROS ignores
    /// undeclared parameters too), wrong types are errors.
    pub fn resolve(args: &RosArgs, full_name: &str) -> Result<(Self, Vec<String>), ParamError> {
        let mut values: Vec<(String, serde_yaml::Value)> = Vec::new();
        for p in &args.params_files {
            let text = std::fs::read_to_string(p).map_err(|e| ParamError::Io {
                path: p.display().to_string(),
                source: e,
            })?;
            values.extend(params_from_yaml(
                &text,
                full_name,
                &p.display().to_string(),
            )?);
        }
        for (name, raw) in &args.params {
            // ROS parses `-p` values as YAML scalars
            let v: serde_yaml::Value = serde_yaml::from_str(raw)
                .unwrap_or_else(|_| serde_yaml::Value::String(raw.clone()));
            values.push((name.clone(), v));
        }
        Self::from_values(values)
    }

    /// Build from (name, value) pairs applied in order over the defaults.
    pub fn from_values(
        values: Vec<(String, serde_yaml::Value)>,
    ) -> Result<(Self, Vec<String>), ParamError> {
        let mut warnings = Vec::new();
        let mut map = match serde_yaml::to_value(NodeParams::default()) {
            Ok(serde_yaml::Value::Mapping(m)) => m,
            _ => serde_yaml::Mapping::new(),
        };
        for (name, v) in values {
            if !PARAMETER_NAMES.contains(&name.as_str()) {
                warnings.push(format!(
                    "ignoring unknown parameter `{name}` (known: {})",
                    PARAMETER_NAMES.join(", ")
                ));
                continue;
            }
            // check the type of each value on its own, so the error names it
            let mut one = serde_yaml::Mapping::new();
            one.insert(serde_yaml::Value::String(name.clone()), v.clone());
            if let Err(e) = serde_yaml::from_value::<NodeParams>(serde_yaml::Value::Mapping(one)) {
                return Err(ParamError::Value {
                    name,
                    message: format!("{} ({})", e, yaml_inline(&v)),
                });
            }
            map.insert(serde_yaml::Value::String(name), v);
        }
        let p: NodeParams =
            serde_yaml::from_value(serde_yaml::Value::Mapping(map)).map_err(|e| {
                ParamError::Value {
                    name: "?".into(),
                    message: e.to_string(),
                }
            })?;
        p.check()?;
        warnings.extend(p.setpoint_warnings());
        Ok((p, warnings))
    }

    fn check(&self) -> Result<(), ParamError> {
        let bad = |name: &str, message: &str| {
            Err(ParamError::Value {
                name: name.into(),
                message: message.into(),
            })
        };
        let in_range = |name: &str, v: u32, lo: u32, hi: u32| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(ParamError::Value {
                    name: name.into(),
                    message: format!("{v} is out of range: must be in [{lo}, {hi}]"),
                })
            }
        };
        in_range(
            "max_concurrent_solves",
            self.max_concurrent_solves,
            1,
            MAX_CONCURRENT_SOLVES,
        )?;
        in_range("threads", self.threads, 0, MAX_THREADS)?;
        in_range("max_intervals", self.max_intervals, 4, MAX_INTERVALS)?;
        in_range("max_starts", self.max_starts, 1, MAX_STARTS)?;
        in_range("max_jobs", self.max_jobs, 1, MAX_JOBS)?;
        in_range(
            "max_request_bytes",
            self.max_request_bytes,
            1024,
            MAX_REQUEST_BYTES,
        )?;
        if self.intervals > self.max_intervals {
            return bad(
                "intervals",
                &format!(
                    "the default {} exceeds max_intervals = {}",
                    self.intervals, self.max_intervals
                ),
            );
        }
        if self.starts > self.max_starts {
            return bad(
                "starts",
                &format!(
                    "the default {} exceeds max_starts = {}",
                    self.starts, self.max_starts
                ),
            );
        }
        if !(self.time_limit_s.is_finite() && (0.0..=MAX_TIME_LIMIT_S).contains(&self.time_limit_s))
        {
            return bad(
                "time_limit_s",
                &format!(
                    "{} is not allowed: must be a finite number in [0, {MAX_TIME_LIMIT_S}] s (0 = none)",
                    self.time_limit_s
                ),
            );
        }
        if !(self.time_scale_s.is_finite() && self.time_scale_s > 0.0 && self.time_scale_s <= 1e6) {
            return bad("time_scale_s", "must be a finite number in (0, 1e6]");
        }
        if !(self.reply_match_timeout_s.is_finite()
            && (0.0..=MAX_REPLY_MATCH_TIMEOUT_S).contains(&self.reply_match_timeout_s))
        {
            return bad(
                "reply_match_timeout_s",
                &format!(
                    "{} is not allowed: must be a finite number in [0, {MAX_REPLY_MATCH_TIMEOUT_S}] s",
                    self.reply_match_timeout_s
                ),
            );
        }
        if self.options.len() > self.max_request_bytes as usize {
            return bad(
                "options",
                &format!(
                    "{} bytes, more than max_request_bytes = {}",
                    self.options.len(),
                    self.max_request_bytes
                ),
            );
        }
        if self.publish_shm {
            if let Err(e) = gaitopt_shm::service_name(&self.shm_service) {
                return bad("shm_service", &e.to_string());
            }
        }
        if let Err(e) = self.options.parse::<toml::Table>() {
            return bad(
                "options",
                &format!("not a TOML table: {}", e.to_string().trim()),
            );
        }
        self.check_robot()
    }

    /// The checks of the robot and setpoint parameters.
    fn check_robot(&self) -> Result<(), ParamError> {
        let bad = |name: &str, message: String| {
            Err(ParamError::Value {
                name: name.into(),
                message,
            })
        };
        let positive_or_unset = |name: &str, v: f64, hi: f64, unit: &str| {
            if v == 0.0 || (v.is_finite() && v > 0.0 && v <= hi) {
                Ok(())
            } else {
                bad(
                    name,
                    format!("{v} is not allowed: must be a finite number in (0, {hi}] {unit}, or 0 for none"),
                )
            }
        };
        positive_or_unset("leg_length_m", self.leg_length_m, 100.0, "m")?;
        positive_or_unset("body_mass_kg", self.body_mass_kg, 1e5, "kg")?;
        positive_or_unset("initial_speed_mps", self.initial_speed_mps, 100.0, "m/s")?;
        if !(self.gravity_mps2.is_finite() && self.gravity_mps2 > 0.0 && self.gravity_mps2 <= 100.0)
        {
            return bad(
                "gravity_mps2",
                format!(
                    "{} is not allowed: must be a finite number in (0, 100] m/s² (9.81 on Earth)",
                    self.gravity_mps2
                ),
            );
        }
        if (self.leg_length_m > 0.0) != (self.body_mass_kg > 0.0) {
            let (set, unset) = if self.leg_length_m > 0.0 {
                ("leg_length_m", "body_mass_kg")
            } else {
                ("body_mass_kg", "leg_length_m")
            };
            return bad(
                unset,
                format!("`{set}` is set but `{unset}` is not: a robot needs both (leg length l and body mass m scale every output to SI)"),
            );
        }
        if self.has_robot() && self.time_scale_s != 1.0 {
            return bad(
                "time_scale_s",
                format!(
                    "= {} contradicts the robot (leg_length_m, gravity_mps2), which sets the time unit √(l/g) itself; leave time_scale_s at 1",
                    self.time_scale_s
                ),
            );
        }
        if !self.library_speeds.is_empty() {
            let [from, to, steps] = self.library_speeds[..] else {
                return bad(
                    "library_speeds",
                    format!(
                        "has {} entries: expected [from, to, steps] (m/s, m/s, count), e.g. [0.3, 1.5, 5]",
                        self.library_speeds.len()
                    ),
                );
            };
            if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from && to <= 100.0) {
                return bad(
                    "library_speeds",
                    format!("[{from}, {to}, {steps}]: needs 0 < from < to ≤ 100 m/s"),
                );
            }
            if !(steps.fract() == 0.0 && (2.0..=f64::from(MAX_LIBRARY_STEPS)).contains(&steps)) {
                return bad(
                    "library_speeds",
                    format!("[{from}, {to}, {steps}]: steps must be a whole number in [2, {MAX_LIBRARY_STEPS}]"),
                );
            }
            if !self.library.is_empty() {
                return bad(
                    "library_speeds",
                    format!("contradicts `library` = `{}`: give one source of the gait library, a file/directory or speeds to build at", self.library),
                );
            }
        }
        let law_ok = match self.library_stride[..] {
            [d] => d.is_finite() && d > 0.0 && d <= 10.0,
            [c, e] => c.is_finite() && c > 0.0 && e.is_finite() && e.abs() <= 5.0,
            _ => false,
        };
        if !law_ok {
            return bad(
                "library_stride",
                format!(
                    "{:?}: expected [D] (a fixed stride length, 0 < D ≤ 10) or [c, e] (D = c·V^e, c > 0, |e| ≤ 5), non-dimensional",
                    self.library_stride
                ),
            );
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= MAX_RATE_HZ) {
            return bad(
                "rate_hz",
                format!(
                    "{} is not allowed: must be a finite number in (0, {MAX_RATE_HZ}] Hz",
                    self.rate_hz
                ),
            );
        }
        if !(self.max_accel_mps2.is_finite()
            && self.max_accel_mps2 > 0.0
            && self.max_accel_mps2 <= 100.0)
        {
            return bad(
                "max_accel_mps2",
                format!(
                    "{} is not allowed: must be a finite number in (0, 100] m/s²",
                    self.max_accel_mps2
                ),
            );
        }
        if !(1..=MAX_STRIDES).contains(&self.strides) {
            return bad(
                "strides",
                format!(
                    "{} is out of range: must be in [1, {MAX_STRIDES}]",
                    self.strides
                ),
            );
        }
        if self.publish_setpoint_shm {
            if let Err(e) = gaitopt_shm::service_name(&self.setpoint_shm_service) {
                return bad("setpoint_shm_service", e.to_string());
            }
            if self.publish_shm && self.setpoint_shm_service == self.shm_service {
                return bad(
                    "setpoint_shm_service",
                    format!(
                        "`{}` is also shm_service: the gaits and the setpoints need two services",
                        self.shm_service
                    ),
                );
            }
        }
        Ok(())
    }

    /// Whether a robot is configured (`leg_length_m` and `body_mass_kg`).
    pub fn has_robot(&self) -> bool {
        self.leg_length_m > 0.0 && self.body_mass_kg > 0.0
    }

    /// Whether the parameters ask for the setpoint stream (a library source
    /// or shared-memory setpoints).
    pub fn setpoints_requested(&self) -> bool {
        !self.library.is_empty() || !self.library_speeds.is_empty() || self.publish_setpoint_shm
    }

    /// The robot of `leg_length_m`, `body_mass_kg` and `gravity_mps2`;
    /// `None` without one. Checked at start-up, so an error is unexpected.
    pub fn robot(
        &self,
    ) -> Option<
        Result<gaitopt_sweep::reference::units::Robot, gaitopt_sweep::reference::units::UnitsError>,
    > {
        self.has_robot().then(|| {
            gaitopt_sweep::reference::units::Robot::new(
                self.leg_length_m,
                self.body_mass_kg,
                self.gravity_mps2,
            )
        })
    }

    /// Warnings of parameters that are legal but do nothing as given.
    ///
    /// Without a robot the node keeps serving `optimize_gait` and its action
    /// but runs no setpoint stream: setpoints are in SI for one robot, and
    /// there is none to scale to.
    pub fn setpoint_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.setpoints_requested() && !self.has_robot() {
            let what: Vec<&str> = [
                (!self.library.is_empty()).then_some("library"),
                (!self.library_speeds.is_empty()).then_some("library_speeds"),
                self.publish_setpoint_shm.then_some("publish_setpoint_shm"),
            ]
            .into_iter()
            .flatten()
            .collect();
            w.push(format!(
                "{} given but no robot (leg_length_m and body_mass_kg are 0): no setpoint stream, no ~/cmd_vel, and ~/load_library answers an error; \
                 the optimize_gait service and action keep serving. Set both, e.g. -p leg_length_m:=0.9 -p body_mass_kg:=30",
                what.join(", ")
            ));
        }
        if !self.library_cache.is_empty() && self.library_speeds.is_empty() {
            w.push(format!(
                "library_cache `{}` is used only with library_speeds (the cache of the library built at start-up); ignored",
                self.library_cache
            ));
        }
        if self.strides != 1 && !self.has_robot() {
            w.push("strides applies to the SI knee JointTrajectory of a robot (leg_length_m, body_mass_kg); ignored without one".into());
        }
        w
    }

    /// `library_speeds` as the speeds to build at, m/s (empty: none).
    pub fn library_speed_grid(&self) -> Vec<f64> {
        let [from, to, steps] = self.library_speeds[..] else {
            return Vec::new();
        };
        let n = steps as usize;
        (0..n)
            .map(|i| from + (to - from) * i as f64 / (n - 1).max(1) as f64)
            .collect()
    }

    /// `time_limit_s` as a duration; `None` when 0 (no limit). Checked: the
    /// value is validated at start-up, and an impossible one gives `None`
    /// rather than a panic.
    pub fn time_limit(&self) -> Option<std::time::Duration> {
        (self.time_limit_s > 0.0)
            .then(|| std::time::Duration::try_from_secs_f64(self.time_limit_s).ok())
            .flatten()
    }

    /// `reply_match_timeout_s` as a duration (checked, as [`Self::time_limit`];
    /// an impossible value gives the default 2 s).
    pub fn reply_match_timeout(&self) -> std::time::Duration {
        std::time::Duration::try_from_secs_f64(self.reply_match_timeout_s)
            .unwrap_or(std::time::Duration::from_secs(2))
    }

    /// Load a params file alone (for tools and tests).
    pub fn from_file(path: &Path, full_name: &str) -> Result<(Self, Vec<String>), ParamError> {
        let args = RosArgs {
            params_files: vec![path.to_path_buf()],
            ..RosArgs::default()
        };
        Self::resolve(&args, full_name)
    }

    /// The problem defaults as a TOML table, the base that requests overlay:
    /// the typed defaults, then `options`. Speed and stride length are left
    /// out when 0 (no default).
    pub fn default_problem_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("model".into(), self.model.clone().into());
        t.insert("cost".into(), self.cost.clone().into());
        t.insert("structure".into(), self.structure.clone().into());
        if self.speed != 0.0 {
            t.insert("speed".into(), self.speed.into());
        }
        if self.stride_length != 0.0 {
            t.insert("stride_length".into(), self.stride_length.into());
        }
        t.insert("max_leg_force".into(), self.max_leg_force.into());
        t.insert("intervals".into(), i64::from(self.intervals).into());
        t.insert("starts".into(), i64::from(self.starts).into());
        t.insert(
            "seed".into(),
            i64::try_from(self.seed).unwrap_or(i64::MAX).into(),
        );
        if let Ok(opts) = self.options.parse::<toml::Table>() {
            for (k, v) in opts {
                t.insert(k, v);
            }
        }
        t
    }
}

/// The parameters as ROS parameter values (declared on the node, so that
/// `ros2 param list /gaitopt` shows them; they are read once, at start-up,
/// and `set_parameters` refuses to change them: [`refuse_parameter_change`]).
pub fn parameter_values(p: &NodeParams) -> Vec<(&'static str, ParameterValue)> {
    use ParameterValue::{Boolean, Double, DoubleArray, Integer, String as S};
    vec![
        ("model", S(p.model.clone())),
        ("cost", S(p.cost.clone())),
        ("structure", S(p.structure.clone())),
        ("speed", Double(p.speed)),
        ("stride_length", Double(p.stride_length)),
        ("max_leg_force", Double(p.max_leg_force)),
        ("intervals", Integer(p.intervals.into())),
        ("starts", Integer(p.starts.into())),
        ("seed", Integer(i64::try_from(p.seed).unwrap_or(i64::MAX))),
        ("options", S(p.options.clone())),
        (
            "max_concurrent_solves",
            Integer(p.max_concurrent_solves.into()),
        ),
        ("time_limit_s", Double(p.time_limit_s)),
        ("threads", Integer(p.threads.into())),
        ("frame_id", S(p.frame_id.clone())),
        ("time_scale_s", Double(p.time_scale_s)),
        ("publish_shm", Boolean(p.publish_shm)),
        ("shm_service", S(p.shm_service.clone())),
        ("loopback_only", Boolean(p.loopback_only)),
        ("reply_match_timeout_s", Double(p.reply_match_timeout_s)),
        ("max_intervals", Integer(p.max_intervals.into())),
        ("max_starts", Integer(p.max_starts.into())),
        ("max_jobs", Integer(p.max_jobs.into())),
        ("max_request_bytes", Integer(p.max_request_bytes.into())),
        ("leg_length_m", Double(p.leg_length_m)),
        ("body_mass_kg", Double(p.body_mass_kg)),
        ("gravity_mps2", Double(p.gravity_mps2)),
        ("library", S(p.library.clone())),
        ("library_speeds", DoubleArray(p.library_speeds.clone())),
        ("library_stride", DoubleArray(p.library_stride.clone())),
        ("library_cache", S(p.library_cache.clone())),
        ("rate_hz", Double(p.rate_hz)),
        ("max_accel_mps2", Double(p.max_accel_mps2)),
        ("initial_speed_mps", Double(p.initial_speed_mps)),
        ("strides", Integer(p.strides.into())),
        ("setpoint_frame_id", S(p.setpoint_frame_id.clone())),
        ("publish_setpoint_shm", Boolean(p.publish_setpoint_shm)),
        ("setpoint_shm_service", S(p.setpoint_shm_service.clone())),
    ]
}

/// The `set_parameters` answer: every change is refused, naming the
/// parameter and why; a set to the current value (as at start-up) is accepted.
pub fn refuse_parameter_change(
    declared: &BTreeMap<&'static str, ParameterValue>,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    match declared.get(name) {
        Some(v) if v == value => Ok(()),
        Some(_) => Err(format!(
            "parameter `{name}` is read-only: gaitopt_node reads its parameters once at start-up; restart it with `-p {name}:=VALUE`"
        )),
        None => Err(format!(
            "unknown parameter `{name}`: gaitopt_node has no such parameter (and its parameters are read-only)"
        )),
    }
}

fn yaml_inline(v: &serde_yaml::Value) -> String {
    serde_yaml::to_string(v)
        .unwrap_or_default()
        .trim()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::parse_ros_args;

    #[test]
    fn shipped_yaml_is_the_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/gaitopt_node.yaml");
        let (p, warnings) = NodeParams::from_file(&path, "/gaitopt").unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(p, NodeParams::default());
    }

    #[test]
    fn files_then_overrides_and_section_matching() {
        let dir = std::env::temp_dir().join(format!("gaitopt-params-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.yaml");
        std::fs::write(
            &f,
            "/**:\n  ros__parameters:\n    intervals: 100\nother:\n  ros__parameters:\n    intervals: 7\n/robot/planner:\n  ros__parameters:\n    starts: 5\n    time_limit_s: 10\n",
        )
        .unwrap();
        let args = parse_ros_args(
            [
                "--ros-args",
                "--params-file",
                f.to_str().unwrap(),
                "-p",
                "starts:=6",
                "-p",
                "structure:=s1 d s2 d",
                "-p",
                "bogus:=1",
            ],
            "gaitopt",
        )
        .unwrap();
        let (p, warnings) = NodeParams::resolve(&args, "/robot/planner").unwrap();
        assert_eq!(p.intervals, 100);
        assert_eq!(p.starts, 6);
        assert_eq!(p.time_limit_s, 10.0);
        assert_eq!(p.structure, "s1 d s2 d");
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("bogus"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_values_are_named() {
        let e = NodeParams::from_values(vec![("intervals".into(), "many".into())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("intervals"), "{e}");
        let e = NodeParams::from_values(vec![(
            "max_concurrent_solves".into(),
            serde_yaml::Value::from(0),
        )])
        .unwrap_err()
        .to_string();
        assert!(e.contains("max_concurrent_solves"), "{e}");
        let e = NodeParams::from_values(vec![("options".into(), "b1 = = 2".into())])
            .unwrap_err()
            .to_string();
        assert!(e.contains("options"), "{e}");
        assert!(key_matches_node("/**/gaitopt", "/a/b/gaitopt"));
        assert!(!key_matches_node("/x/gaitopt", "/gaitopt"));
    }

    #[test]
    fn durations_and_limits_are_bounded_at_start_up() {
        let err = |name: &str, v: serde_yaml::Value| {
            NodeParams::from_values(vec![(name.into(), v)])
                .unwrap_err()
                .to_string()
        };
        // ≥ 1.9e19 s panicked in Duration::from_secs_f64 on every request
        for (name, v) in [
            ("time_limit_s", 1.9e19),
            ("time_limit_s", 1e300),
            ("time_limit_s", 86_401.0),
            ("time_limit_s", -1.0),
            ("reply_match_timeout_s", 1.9e19),
            ("reply_match_timeout_s", 61.0),
        ] {
            let e = err(name, v.into());
            assert!(e.contains(name), "{e}");
        }
        let e = err("time_limit_s", serde_yaml::Value::from(f64::INFINITY));
        assert!(e.contains("time_limit_s"), "{e}");
        for (name, v) in [
            ("threads", 257),
            ("threads", 100_000),
            ("max_concurrent_solves", 65),
            ("max_intervals", 2001),
            ("max_intervals", 3),
            ("max_starts", 0),
            ("max_starts", 257),
            ("max_jobs", 0),
            ("max_request_bytes", 100),
        ] {
            let e = err(name, v.into());
            assert!(e.contains(name), "{name}: {e}");
        }
        let (p, _) = NodeParams::from_values(vec![
            ("threads".into(), 256.into()),
            ("time_limit_s".into(), 86_400.0.into()),
            ("reply_match_timeout_s".into(), 60.0.into()),
        ])
        .unwrap();
        assert_eq!(p.time_limit(), Some(std::time::Duration::from_secs(86_400)));
        assert_eq!(p.reply_match_timeout(), std::time::Duration::from_secs(60));
        let p = NodeParams {
            time_limit_s: 0.0,
            ..NodeParams::default()
        };
        assert_eq!(p.time_limit(), None);
        // defaults beyond the per-request limits are refused at start-up
        let e = NodeParams::from_values(vec![
            ("intervals".into(), 800.into()),
            ("max_intervals".into(), 500.into()),
        ])
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("intervals") && e.contains("max_intervals"),
            "{e}"
        );
        // unchecked, an impossible value still does not panic
        let p = NodeParams {
            time_limit_s: 1e300,
            reply_match_timeout_s: f64::NAN,
            ..NodeParams::default()
        };
        assert_eq!(p.time_limit(), None);
        assert_eq!(p.reply_match_timeout(), std::time::Duration::from_secs(2));
    }

    #[test]
    fn robot_parameters_are_checked_and_warned() {
        let err = |vals: Vec<(&str, serde_yaml::Value)>| {
            NodeParams::from_values(vals.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
                .unwrap_err()
                .to_string()
        };
        let y = |s: &str| serde_yaml::from_str::<serde_yaml::Value>(s).unwrap();
        // one of the two robot parameters alone names the other
        let e = err(vec![("leg_length_m", y("0.9"))]);
        assert!(e.contains("body_mass_kg"), "{e}");
        let e = err(vec![("body_mass_kg", y("30"))]);
        assert!(e.contains("leg_length_m"), "{e}");
        let robot = || vec![("leg_length_m", y("0.9")), ("body_mass_kg", y("30"))];
        for (name, v, needle) in [
            ("gravity_mps2", ".nan", "gravity_mps2"),
            ("leg_length_m", "-1", "leg_length_m"),
            ("library_speeds", "[0.3, 1.5]", "library_speeds"),
            ("library_speeds", "[1.5, 0.3, 5]", "from < to"),
            ("library_speeds", "[0.3, 1.5, 2.5]", "whole number"),
            ("library_stride", "[1, 2, 3]", "library_stride"),
            ("rate_hz", "1001", "rate_hz"),
            ("max_accel_mps2", "0", "max_accel_mps2"),
            ("strides", "0", "strides"),
            ("time_scale_s", "0.3", "time_scale_s"),
        ] {
            let mut vals = robot();
            vals.push((name, y(v)));
            let e = err(vals);
            assert!(e.contains(needle), "{name} = {v}: {e}");
        }
        let mut vals = robot();
        vals.push(("library", y("/x")));
        vals.push(("library_speeds", y("[0.3, 1.5, 5]")));
        assert!(err(vals).contains("contradicts `library`"));
        // a good robot: the grid of library_speeds, inclusive of both ends
        let mut vals: Vec<(String, serde_yaml::Value)> = robot()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        vals.push(("library_speeds".into(), y("[0.3, 1.5, 5]")));
        let (p, w) = NodeParams::from_values(vals).unwrap();
        assert!(w.is_empty(), "{w:?}");
        let grid = p.library_speed_grid();
        assert_eq!(grid.len(), 5);
        for (a, b) in grid.iter().zip([0.3, 0.6, 0.9, 1.2, 1.5]) {
            assert!((a - b).abs() < 1e-12, "{grid:?}");
        }
        assert_eq!((grid[0], grid[4]), (0.3, 1.5)); // the ends exactly
        assert!(p.robot().unwrap().is_ok());
        // setpoints asked for without a robot: a warning, not an error
        let (p, w) = NodeParams::from_values(vec![("library".into(), y("/x"))]).unwrap();
        assert!(!p.has_robot());
        assert!(
            w.iter()
                .any(|w| w.contains("no robot") && w.contains("leg_length_m")),
            "{w:?}"
        );
    }

    #[test]
    fn default_table_skips_unset_speed_and_merges_options() {
        let p = NodeParams {
            options: "smoothing = 0.001".into(),
            speed: 0.5,
            ..NodeParams::default()
        };
        let t = p.default_problem_table();
        assert_eq!(t["speed"].as_float(), Some(0.5));
        assert!(!t.contains_key("stride_length"));
        assert_eq!(t["smoothing"].as_float(), Some(0.001));
    }
}
