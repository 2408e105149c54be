//! The start-up checks of the parameters: each one's own range (declared in
//! the table), then the checks that involve several parameters or more than
//! a range; and the warnings of parameters that are legal but do nothing.

use super::table::MAX_LIBRARY_STEPS;
use super::{NodeParams, ParamError};

/// The typed problem parameters, in the order an error is attributed.
const TYPED_PROBLEM: [&str; 9] = [
    "model",
    "cost",
    "structure",
    "intervals",
    "starts",
    "max_leg_force",
    "stride_length",
    "speed",
    "seed",
];

/// The cores of this machine (1 if unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The most solver threads that `threads × max_concurrent_solves` may ask
/// for: 4 × the cores, at least 16. `threads = 0` shares rayon's one pool
/// of a thread per core, whatever `max_concurrent_solves`.
pub fn max_solve_threads() -> usize {
    (4 * cores()).max(16)
}

/// `Err` naming `name` with `message`.
fn bad(name: &str, message: String) -> Result<(), ParamError> {
    Err(ParamError::Value {
        name: name.into(),
        message,
    })
}

impl NodeParams {
    /// Every check, the first failure named: the declared ranges in
    /// declaration order, then the serving and the robot parameters' checks.
    pub(super) fn check(&self) -> Result<(), ParamError> {
        self.check_ranges()?;
        self.check_serving()?;
        self.check_threads()?;
        self.check_robot()?;
        self.check_default_problem().map(|_| ())
    }

    /// `threads × max_concurrent_solves` against [`max_solve_threads`].
    fn check_threads(&self) -> Result<(), ParamError> {
        let total = u64::from(self.threads) * u64::from(self.max_concurrent_solves);
        let bound = max_solve_threads() as u64;
        if total > bound {
            return bad(
                "threads",
                format!(
                    "{} threads × max_concurrent_solves {} = {total} solver threads, more than {bound} (4 × the {} cores, at least 16); lower threads or max_concurrent_solves",
                    self.threads,
                    self.max_concurrent_solves,
                    cores()
                ),
            );
        }
        Ok(())
    }

    /// The node's default problem, built and validated as a request that
    /// sets nothing would be (with a stand-in V and D where the node has no
    /// default): a bad default fails here, naming its parameter, instead of
    /// failing every request later.
    pub fn check_default_problem(&self) -> Result<gaitopt::spec::ProblemSpec, ParamError> {
        use crate::msgs::OptimizeGaitRequest;
        let req = OptimizeGaitRequest {
            speed: if self.speed == 0.0 { 0.4 } else { 0.0 },
            stride_length: if self.stride_length == 0.0 { 1.0 } else { 0.0 },
            ..OptimizeGaitRequest::default()
        };
        let e = match crate::request::build_spec(self, &req) {
            Ok(spec) => return Ok(spec),
            Err(e) => e.to_string(),
        };
        // the typed parameters alone: does `options` make it fail?
        let typed = NodeParams {
            options: String::new(),
            ..self.clone()
        };
        let name = if crate::request::build_spec(&typed, &req).is_ok() {
            "options"
        } else {
            TYPED_PROBLEM
                .iter()
                .copied()
                .find(|n| e.contains(&format!("`{n}`")))
                .unwrap_or("model")
        };
        Err(ParamError::Value {
            name: name.into(),
            message: format!("the node's default problem is invalid: {e}"),
        })
    }

    /// The defaults against the limits, `options`, and the shared-memory
    /// service name.
    fn check_serving(&self) -> Result<(), ParamError> {
        if self.intervals > self.max_intervals {
            return bad(
                "intervals",
                format!(
                    "the default {} exceeds max_intervals = {}",
                    self.intervals, self.max_intervals
                ),
            );
        }
        if self.starts > self.max_starts {
            return bad(
                "starts",
                format!(
                    "the default {} exceeds max_starts = {}",
                    self.starts, self.max_starts
                ),
            );
        }
        if self.options.len() > self.max_request_bytes as usize {
            return bad(
                "options",
                format!(
                    "{} bytes, more than max_request_bytes = {}",
                    self.options.len(),
                    self.max_request_bytes
                ),
            );
        }
        if self.publish_shm {
            if let Err(e) = gaitopt_shm::service_name(&self.shm_service) {
                return bad("shm_service", e.to_string());
            }
        }
        if let Err(e) = self.options.parse::<toml::Table>() {
            return bad(
                "options",
                format!("not a TOML table: {}", e.to_string().trim()),
            );
        }
        Ok(())
    }

    /// The robot (both of its parameters or neither), the library sources
    /// and the setpoint service name.
    fn check_robot(&self) -> Result<(), ParamError> {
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
        self.check_library()?;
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

    /// `library_speeds` (its form, and one library source only) and
    /// `library_stride`.
    fn check_library(&self) -> Result<(), ParamError> {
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
        if !self.library_dir.is_empty() && !std::path::Path::new(&self.library_dir).is_dir() {
            return bad(
                "library_dir",
                format!(
                    "`{}` is not a directory: give the directory ~/load_library may load from, or \"\" for none",
                    self.library_dir
                ),
            );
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
        Ok(())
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
        if self.transition_strides != 2 && !self.solve_between_speeds {
            w.push("transition_strides needs solve_between_speeds (transitions are solved by its worker); ignored with solve_between_speeds:=false".into());
        }
        if self.setpoint_priority != 0 && !self.has_robot() {
            w.push("setpoint_priority applies to the setpoint thread of a robot (leg_length_m, body_mass_kg); ignored without one".into());
        }
        if self.strides != 1 && !self.has_robot() {
            w.push("strides applies to the SI knee JointTrajectory of a robot (leg_length_m, body_mass_kg); ignored without one".into());
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_and_limits_are_bounded_at_start_up() {
        let err = |name: &str, v: serde_yaml::Value| {
            NodeParams::from_values(vec![(name.into(), v)])
                .unwrap_err()
                .to_string()
        };
        // ≥ 1.9e19 s would panic in Duration::from_secs_f64 on every request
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
        // within its range, but 256 × 2 solves is more threads than cores × 4
        let e = err("threads", 256.into());
        assert!(e.contains("max_concurrent_solves"), "{e}");
        let (p, _) = NodeParams::from_values(vec![
            ("threads".into(), 8.into()),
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
        // the default problem is built and validated, naming its parameter
        for (name, v, named) in [
            ("model", "bogus", "model"),
            ("intervals", "3", "intervals"),
            ("starts", "0", "starts"),
            ("speed", "-1", "speed"),
            ("speed", ".nan", "speed"),
            ("max_leg_force", ".nan", "max_leg_force"),
            ("options", "intervals = 5000", "options"),
            ("time_limit_s", "1e-9", "time_limit_s"),
        ] {
            let v: serde_yaml::Value = serde_yaml::from_str(v).unwrap();
            let e = err(name, v);
            assert!(
                e.starts_with(&format!("parameter `{named}`")),
                "{name}: {e}"
            );
        }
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
            ("rate_hz", "1e-21", "rate_hz"),
            ("library_dir", "/nonexistent/dir", "library_dir"),
            ("max_accel_mps2", "0", "max_accel_mps2"),
            ("strides", "0", "strides"),
            ("setpoint_priority", "-1", "setpoint_priority"),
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
    fn range_messages_name_the_parameter_and_its_range_as_before() {
        let cases = [
            (
                "max_concurrent_solves",
                "0",
                "0 is out of range: must be in [1, 64]",
            ),
            ("threads", "257", "257 is out of range: must be in [0, 256]"),
            (
                "max_intervals",
                "3",
                "3 is out of range: must be in [4, 2000]",
            ),
            (
                "max_starts",
                "257",
                "257 is out of range: must be in [1, 256]",
            ),
            ("max_jobs", "0", "0 is out of range: must be in [1, 4096]"),
            (
                "max_request_bytes",
                "100",
                "100 is out of range: must be in [1024, 16777216]",
            ),
            (
                "time_limit_s",
                "-1",
                "-1 is not allowed: must be a finite number in [0.1, 86400] s, or 0 for none",
            ),
            ("time_scale_s", "0", "must be a finite number in (0, 1e6]"),
            (
                "reply_match_timeout_s",
                "61",
                "61 is not allowed: must be a finite number in [0, 60] s",
            ),
            (
                "leg_length_m",
                "-1",
                "-1 is not allowed: must be a finite number in (0, 100] m, or 0 for none",
            ),
            (
                "body_mass_kg",
                "1000000.0",
                "1000000 is not allowed: must be a finite number in (0, 100000] kg, or 0 for none",
            ),
            (
                "gravity_mps2",
                "0",
                "0 is not allowed: must be a finite number in (0, 100] m/s² (9.81 on Earth)",
            ),
            (
                "rate_hz",
                "1001",
                "1001 is not allowed: must be a finite number in [1, 1000] Hz",
            ),
            (
                "max_library_bytes",
                "100",
                "100 is out of range: must be in [4096, 1073741824]",
            ),
            (
                "max_accel_mps2",
                "0",
                "0 is not allowed: must be a finite number in (0, 100] m/s²",
            ),
            (
                "resolve_deadline_s",
                "0",
                "0 is not allowed: must be a finite number in (0, 60] s",
            ),
            (
                "initial_speed_mps",
                ".nan",
                "NaN is not allowed: must be a finite number in (0, 100] m/s, or 0 for none",
            ),
            ("strides", "0", "0 is out of range: must be in [1, 100]"),
            (
                "setpoint_priority",
                "100",
                "100 is out of range: must be in [0, 99]",
            ),
            (
                "transition_strides",
                "4",
                "4 is out of range: must be in [0, 3]",
            ),
        ];
        for (name, v, message) in cases {
            let v: serde_yaml::Value = serde_yaml::from_str(v).unwrap();
            let e = NodeParams::from_values(vec![(name.into(), v)])
                .unwrap_err()
                .to_string();
            assert_eq!(e, format!("parameter `{name}`: {message}"));
        }
        let ranged = super::super::PARAMETERS
            .iter()
            .filter(|p| p.range.is_some())
            .count();
        assert_eq!(ranged, cases.len(), "a range without a case here");
    }
}
