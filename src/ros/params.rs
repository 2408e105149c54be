//! The node's parameters: `config/gaitopt_node.yaml` in the standard
//! `node_name: ros__parameters:` form, `--params-file` files and `-p`
//! overrides, resolved once at start-up.

use super::args::RosArgs;
use serde::{Deserialize, Serialize};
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
    /// service `shm_service` (`gaitopt::shm`, docs/shm.md).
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
            shm_service: crate::shm::DEFAULT_SERVICE_NAME.into(),
            loopback_only: false,
            reply_match_timeout_s: 2.0,
            max_intervals: 1000,
            max_starts: 16,
            max_jobs: 48,
            max_request_bytes: 65_536,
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
            if let Err(e) = crate::shm::service_name(&self.shm_service) {
                return bad("shm_service", &e.to_string());
            }
        }
        if let Err(e) = self.options.parse::<toml::Table>() {
            return bad(
                "options",
                &format!("not a TOML table: {}", e.to_string().trim()),
            );
        }
        Ok(())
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

fn yaml_inline(v: &serde_yaml::Value) -> String {
    serde_yaml::to_string(v)
        .unwrap_or_default()
        .trim()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::args::parse_ros_args;

    #[test]
    fn shipped_yaml_is_the_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/gaitopt_node.yaml");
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
