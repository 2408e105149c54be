//! From a service request to a validated [`ProblemSpec`], and from a
//! [`Solution`] to the published messages.
//!
//! The spec is built in layers of TOML tables, so that any `ProblemSpec`
//! field, present or future, can be set without changes here:
//! the node's defaults ([`NodeParams::default_problem_table`]), then the
//! request's set typed fields, then the request's `options` table; the result
//! is deserialised into `ProblemSpec` and validated.

use super::msgs::{
    GaitPhase, GaitTrajectory, Header, JointTrajectory, JointTrajectoryPoint, OptimizeGaitRequest,
    RosDuration, Time,
};
use super::params::NodeParams;
use gaitopt::search::Solution;
use gaitopt::spec::{ProblemSpec, SpecError, SpecPatch};

/// Why a request cannot be solved as asked.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// `options` is not a TOML table.
    #[error("invalid `options`: not a TOML table of ProblemSpec fields: {0}")]
    Options(String),
    /// A typed field cannot be represented (e.g. a seed beyond TOML's i64).
    #[error("invalid `{field}` = {value}: {allowed}")]
    Field {
        /// The request field.
        field: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The merged fields do not form a `ProblemSpec` (unknown model, unknown
    /// key, wrong type, missing speed, …).
    #[error("invalid request: {0}")]
    Spec(String),
    /// A field is out of range.
    #[error("{0}")]
    Invalid(#[from] SpecError),
    /// The request asks for more work than the node allows.
    #[error("`{field}` = {value} is over the node's limit of {limit} (parameter {parameter})")]
    Limit {
        /// The request field (or `structures × starts`).
        field: &'static str,
        /// What was asked.
        value: usize,
        /// The limit.
        limit: usize,
        /// The node parameter that sets the limit.
        parameter: &'static str,
    },
    /// A string field, or the whole request, is longer than allowed.
    #[error("`{field}` is {bytes} bytes long, more than the {limit} allowed ({why})")]
    TooLong {
        /// The request field, or `request` for all strings together.
        field: &'static str,
        /// Its length in bytes.
        bytes: usize,
        /// The limit in bytes.
        limit: usize,
        /// Where the limit comes from.
        why: &'static str,
    },
}

/// Longest `model`, `cost` or `structure` string of a request, in bytes.
pub const MAX_NAME_BYTES: usize = 256;

/// Longest `message` of a reply, in bytes; longer ones (that echo a long bad
/// value) are cut in the middle by [`truncate_message`].
pub const MAX_MESSAGE_BYTES: usize = 1024;

/// `s`, cut in the middle to at most about `max` bytes (on char boundaries),
/// with a note of how much was left out: error messages name the field first
/// and the allowed values last, and echo the bad value in between.
pub fn truncate_message(s: &str, max: usize) -> String {
    if s.len() <= max {
        return s.to_string();
    }
    let head_len = max * 3 / 4;
    let tail_len = max / 8;
    let mut h = head_len.min(s.len());
    while !s.is_char_boundary(h) {
        h -= 1;
    }
    let mut t = s.len().saturating_sub(tail_len).max(h);
    while !s.is_char_boundary(t) {
        t += 1;
    }
    format!("{} …[{} bytes cut]… {}", &s[..h], t - h, &s[t..])
}

/// Size checks that come before any parsing: every string field, and all of
/// them together, against [`MAX_NAME_BYTES`] and `max_request_bytes`.
pub fn check_size(params: &NodeParams, req: &OptimizeGaitRequest) -> Result<(), RequestError> {
    for (field, v) in [
        ("model", &req.model),
        ("cost", &req.cost),
        ("structure", &req.structure),
    ] {
        if v.len() > MAX_NAME_BYTES {
            return Err(RequestError::TooLong {
                field,
                bytes: v.len(),
                limit: MAX_NAME_BYTES,
                why: "longest model, cost or structure name",
            });
        }
    }
    let limit = params.max_request_bytes as usize;
    if req.options.len() > limit {
        return Err(RequestError::TooLong {
            field: "options",
            bytes: req.options.len(),
            limit,
            why: "parameter max_request_bytes",
        });
    }
    let total = req.model.len() + req.cost.len() + req.structure.len() + req.options.len() + 64;
    if total > limit {
        return Err(RequestError::TooLong {
            field: "request",
            bytes: total,
            limit,
            why: "parameter max_request_bytes",
        });
    }
    Ok(())
}

/// The node's per-request work limits on a valid spec, after de-duplicating
/// `auto_structures` (a structure named twice is solved once).
pub fn apply_limits(params: &NodeParams, spec: &mut ProblemSpec) -> Result<(), RequestError> {
    let mut seen = Vec::with_capacity(spec.auto_structures.len());
    spec.auto_structures.retain(|s| {
        if seen.contains(s) {
            false
        } else {
            seen.push(s.clone());
            true
        }
    });
    let over = |field, value: usize, limit: u32, parameter| {
        if value > limit as usize {
            Err(RequestError::Limit {
                field,
                value,
                limit: limit as usize,
                parameter,
            })
        } else {
            Ok(())
        }
    };
    over(
        "intervals",
        spec.solver.intervals,
        params.max_intervals,
        "max_intervals",
    )?;
    over(
        "double_intervals",
        spec.double_stance_intervals(),
        params.max_intervals,
        "max_intervals",
    )?;
    over(
        "starts",
        spec.solver.starts,
        params.max_starts,
        "max_starts",
    )?;
    let jobs = spec.structures().len().saturating_mul(spec.solver.starts);
    over("structures × starts", jobs, params.max_jobs, "max_jobs")?;
    Ok(())
}

/// The spec that `req` asks for on a node with parameters `params`: the
/// node's default problem, then the request's set typed fields, then its
/// `options` table, each field set through a [`SpecPatch`].
pub fn build_spec(
    params: &NodeParams,
    req: &OptimizeGaitRequest,
) -> Result<ProblemSpec, RequestError> {
    check_size(params, req)?;
    let base = params.default_problem_table();
    let mut patch = SpecPatch::new();
    for (k, v) in [
        ("model", &req.model),
        ("cost", &req.cost),
        ("structure", &req.structure),
    ] {
        if !v.trim().is_empty() {
            patch.set(k, v.trim())?;
        }
    }
    // 0 is "unset"; anything else (NaN and negatives included) is used and validated
    for (k, v) in [
        ("speed", req.speed),
        ("stride_length", req.stride_length),
        ("max_leg_force", req.max_leg_force),
    ] {
        if v != 0.0 {
            patch.set(k, v)?;
        }
    }
    for (k, v) in [("intervals", req.intervals), ("starts", req.starts)] {
        if v != 0 {
            patch.set(k, i64::from(v))?;
        }
    }
    if req.seed != 0 {
        let s = i64::try_from(req.seed).map_err(|_| RequestError::Field {
            field: "seed",
            value: req.seed.to_string(),
            allowed: format!("must be at most {}", i64::MAX),
        })?;
        patch.set("seed", s)?;
    }
    if !req.options.trim().is_empty() {
        let opts: toml::Table = req
            .options
            .parse()
            .map_err(|e: toml::de::Error| RequestError::Options(one_line(&e.to_string())))?;
        patch.set_all(opts)?;
    }
    let given: Vec<&str> = patch.fields().collect();
    for (k, what) in [("speed", "V"), ("stride_length", "D")] {
        if !base.contains_key(k) && !given.contains(&k) {
            return Err(RequestError::Field {
                field: if k == "speed" { "speed" } else { "stride_length" },
                value: "0 (unset)".into(),
                allowed: format!(
                    "required: set {what} in (0, 10] in the request (the node has no default `{k}` parameter)"
                ),
            });
        }
    }
    let mut spec = patch.apply_to_table(base, "request").map_err(|e| match e {
        SpecError::Parse { message, .. } => RequestError::Spec(one_line(&message)),
        other => RequestError::Invalid(other),
    })?;
    spec.validate()?;
    apply_limits(params, &mut spec)?;
    Ok(spec)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Indices of the samples that remain when every phase boundary, which
/// [`gaitopt::solution::Samples`] lists twice (left and right limit), is kept
/// once, as its right limit, so that `t` is strictly increasing (by more
/// than 2 ns, so that nanosecond `time_from_start`s stay strictly increasing).
pub fn strictly_increasing_indices(t: &[f64]) -> Vec<usize> {
    const TOL: f64 = 2e-9;
    let mut keep: Vec<usize> = Vec::with_capacity(t.len());
    for (i, &ti) in t.iter().enumerate() {
        if !ti.is_finite() {
            continue;
        }
        match keep.last() {
            Some(&j) if ti - t[j] <= TOL => {
                if let Some(last) = keep.last_mut() {
                    *last = i; // the right limit replaces the left
                }
            }
            _ => keep.push(i),
        }
    }
    keep
}

/// The `GaitTrajectory` message of a solution.
pub fn trajectory_message(sol: &Solution, frame_id: &str) -> GaitTrajectory {
    let g = &sol.gait;
    let s = &g.samples;
    let keep = strictly_increasing_indices(&s.t);
    let pick = |v: &Vec<f64>| -> Vec<f64> {
        if v.len() == s.t.len() {
            keep.iter().map(|&i| v[i]).collect()
        } else {
            Vec::new()
        }
    };
    GaitTrajectory {
        header: Header {
            stamp: Time::now(),
            frame_id: frame_id.to_string(),
        },
        model: sol.model.clone(),
        cost_model: sol.cost_model.clone(),
        speed: sol.speed,
        stride_length: sol.stride_length,
        period: sol.period,
        structure: g.structure.clone(),
        gait_class: g.gait_class.to_string(),
        cost: g.cost,
        metabolic_cost: g.metabolic_cost,
        objective: g.objective,
        positive_work: g.positive_work,
        negative_work: g.negative_work,
        cost_of_transport: g.cost_of_transport,
        peak_leg_force: g.peak_leg_force,
        phases: g
            .phases
            .iter()
            .map(|p| GaitPhase {
                kind: p.kind.to_string(),
                start: p.start,
                duration: p.duration,
            })
            .collect(),
        foot_positions: g.foot_positions.to_vec(),
        t: pick(&s.t),
        x: pick(&s.x),
        y: pick(&s.y),
        vx: pick(&s.vx),
        vy: pick(&s.vy),
        leg_force_1: pick(&s.leg_force_1),
        leg_force_2: pick(&s.leg_force_2),
        leg_length_1: pick(&s.leg_length_1),
        leg_length_2: pick(&s.leg_length_2),
        knee_moment_1: pick(&s.knee_moment_1),
        knee_moment_2: pick(&s.knee_moment_2),
        knee_angle_1: pick(&s.knee_angle_1),
        knee_angle_2: pick(&s.knee_angle_2),
        solver_status: sol.status.to_string(),
        iterations: u32::try_from(sol.solver.iterations).unwrap_or(u32::MAX),
        solve_time_s: sol.total_wall_time_s,
    }
}

/// Joint names of the knee trajectory: leg 1 is the left, leg 2 the right leg.
pub const KNEE_JOINTS: [&str; 2] = ["left_knee", "right_knee"];

/// The knee `JointTrajectory` of a gait message, or `None` unless it has knee
/// samples (kneed models). Positions are knee angles, efforts knee moments;
/// `time_from_start` is `t × time_scale_s` seconds.
pub fn knee_trajectory(traj: &GaitTrajectory, time_scale_s: f64) -> Option<JointTrajectory> {
    let n = traj.t.len();
    let full = |v: &Vec<f64>| v.len() == n;
    if n == 0
        || !(full(&traj.knee_angle_1)
            && full(&traj.knee_angle_2)
            && full(&traj.knee_moment_1)
            && full(&traj.knee_moment_2))
    {
        return None;
    }
    let t0 = traj.t[0];
    let points = (0..n)
        .map(|i| JointTrajectoryPoint {
            positions: vec![traj.knee_angle_1[i], traj.knee_angle_2[i]],
            velocities: Vec::new(),
            accelerations: Vec::new(),
            effort: vec![traj.knee_moment_1[i], traj.knee_moment_2[i]],
            time_from_start: RosDuration::from_secs_f64((traj.t[i] - t0) * time_scale_s),
        })
        .collect();
    Some(JointTrajectory {
        header: traj.header.clone(),
        joint_names: KNEE_JOINTS.iter().map(|s| s.to_string()).collect(),
        points,
    })
}

/// The knee `JointTrajectory` of a gait message in SI units for `robot`,
/// spanning `strides` strides (parameter `strides`), or `None` unless it has
/// knee samples. `time_from_start` is t·√(l/g) s (stride k shifted by k·T),
/// positions are knee angles in rad, velocities their time derivative in rad/s
/// (central differences of the samples; one-sided at the ends of the stride),
/// efforts knee moments × m g l in N·m (README "Robot units").
///
/// When the samples end at t₀ + T, that last sample is the next stride's
/// first: it is written once, so the points stay strictly increasing in time.
pub fn knee_trajectory_si(
    traj: &GaitTrajectory,
    robot: &gaitopt_sweep::reference::units::Robot,
    strides: u32,
) -> Option<JointTrajectory> {
    let one = knee_trajectory(traj, 1.0)?;
    let n = traj.t.len();
    let t0 = traj.t[0];
    let time_s = robot.time_s();
    let moment_nm = robot.moment_nm();
    let rate = |a: &[f64], i: usize| -> f64 {
        let (j, k) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let dt = traj.t[k] - traj.t[j];
        if dt > 0.0 {
            (a[k] - a[j]) / (dt * time_s)
        } else {
            0.0
        }
    };
    let velocities: Vec<[f64; 2]> = (0..n)
        .map(|i| [rate(&traj.knee_angle_1, i), rate(&traj.knee_angle_2, i)])
        .collect();
    let period = traj.period;
    let closes = period > 0.0 && ((traj.t[n - 1] - t0) - period).abs() <= 1e-9 * period.max(1.0);
    let mut points = Vec::with_capacity(n * strides.max(1) as usize);
    for k in 0..strides.max(1) {
        let first = if k > 0 && closes { 1 } else { 0 };
        for (i, p) in one.points.iter().enumerate().skip(first) {
            points.push(JointTrajectoryPoint {
                positions: p.positions.clone(),
                velocities: velocities[i].to_vec(),
                accelerations: Vec::new(),
                effort: p.effort.iter().map(|m| m * moment_nm).collect(),
                time_from_start: RosDuration::from_secs_f64(
                    (f64::from(k) * period + traj.t[i] - t0) * time_s,
                ),
            });
        }
        if !closes && k + 1 < strides {
            // samples that stop short of T cannot be chained without a gap
            // in the trajectory's timing being a guess; one stride only
            break;
        }
    }
    Some(JointTrajectory {
        header: one.header,
        joint_names: one.joint_names,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req() -> OptimizeGaitRequest {
        OptimizeGaitRequest {
            speed: 0.39,
            stride_length: 1.36,
            ..Default::default()
        }
    }

    #[test]
    fn layers_defaults_typed_fields_then_options() {
        let p = NodeParams {
            intervals: 100,
            options: "smoothing = 0.005\nb2 = 2".into(),
            ..NodeParams::default()
        };
        let mut r = req();
        r.structure = "s1 d s2 d".into();
        r.starts = 2;
        r.options = "b1 = 3\nintervals = 50".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.solver.intervals, 50); // options beat typed fields and defaults
        assert_eq!(s.solver.starts, 2);
        assert_eq!((s.cost.b1, s.cost.b2, s.cost.smoothing), (3.0, 2.0, 0.005));
        assert_eq!(s.structure, "s1 d s2 d".parse().unwrap());
        assert_eq!(s.constraints.max_leg_force, 3.0);
    }

    #[test]
    fn model_and_cost_strings_and_model_tables() {
        use gaitopt::cost::TermKind;
        use gaitopt::model::ModelKind;
        let p = NodeParams::default();
        let mut r = req();
        r.model = "kneed".into();
        r.cost = "0.9*work + 0.1*force-power".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.model.kind, ModelKind::Kneed);
        assert_eq!(
            s.cost.expr.terms,
            vec![(0.9, TermKind::Work), (0.1, TermKind::ForcePower)]
        );
        // a table model through `options` replaces the typed string
        r.options = "model = { kind = \"springy-telescoping\", stiffness = 12.0 }".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.model.kind, ModelKind::SpringyTelescoping);
        assert_eq!(s.model.stiffness, Some(12.0));
        r.options.clear();
        r.cost = "work + walking".into();
        let e = build_spec(&p, &r).unwrap_err().to_string();
        assert!(e.contains("walking"), "{e}");
    }

    #[test]
    fn bad_requests_name_the_field() {
        let p = NodeParams::default();
        let check = |r: OptimizeGaitRequest, needle: &str| {
            let e = build_spec(&p, &r).unwrap_err().to_string();
            assert!(e.contains(needle), "`{needle}` not in: {e}");
        };
        check(
            OptimizeGaitRequest {
                speed: f64::NAN,
                ..req()
            },
            "speed",
        );
        check(
            OptimizeGaitRequest {
                speed: -1.0,
                ..req()
            },
            "speed",
        );
        check(
            OptimizeGaitRequest {
                model: "wheel".into(),
                ..req()
            },
            "wheel",
        );
        check(
            OptimizeGaitRequest {
                options: "b1 = = 2".into(),
                ..req()
            },
            "options",
        );
        check(
            OptimizeGaitRequest {
                intervals: 5000,
                ..req()
            },
            "intervals",
        );
        check(
            OptimizeGaitRequest {
                options: "no_such_field = 1".into(),
                ..req()
            },
            "no_such_field",
        );
        check(
            OptimizeGaitRequest {
                speed: 0.0,
                ..req()
            },
            "speed",
        );
    }

    #[test]
    fn boundary_duplicates_are_dropped() {
        let t = [0.0, 0.1, 0.2, 0.2, 0.3, 0.3 + 1e-12, 0.4];
        assert_eq!(strictly_increasing_indices(&t), vec![0, 1, 3, 5, 6]);
        let t = [0.0, 0.0, 0.0];
        assert_eq!(strictly_increasing_indices(&t), vec![2]);
    }

    #[test]
    fn knee_trajectory_only_with_knee_samples() {
        let mut g = GaitTrajectory {
            t: vec![0.0, 0.5, 1.0],
            ..Default::default()
        };
        assert!(knee_trajectory(&g, 1.0).is_none());
        g.knee_angle_1 = vec![0.1, 0.2, 0.3];
        g.knee_angle_2 = vec![0.3, 0.2, 0.1];
        g.knee_moment_1 = vec![1.0, 2.0, 3.0];
        g.knee_moment_2 = vec![3.0, 2.0, 1.0];
        let k = knee_trajectory(&g, 2.0).unwrap();
        assert_eq!(k.joint_names, vec!["left_knee", "right_knee"]);
        assert_eq!(k.points.len(), 3);
        assert_eq!(k.points[1].positions, vec![0.2, 0.2]);
        assert_eq!(k.points[2].effort, vec![3.0, 1.0]);
        assert_eq!(k.points[2].time_from_start.as_nanos(), 2_000_000_000);
    }

    #[test]
    fn knee_trajectory_si_scales_and_repeats_strides() {
        let g = GaitTrajectory {
            period: 1.0,
            t: vec![0.0, 0.5, 1.0],
            knee_angle_1: vec![0.1, 0.3, 0.1],
            knee_angle_2: vec![0.3, 0.1, 0.3],
            knee_moment_1: vec![1.0, 2.0, 1.0],
            knee_moment_2: vec![2.0, 1.0, 2.0],
            ..Default::default()
        };
        let robot = gaitopt_sweep::reference::units::Robot::new(0.9, 30.0, 9.81).unwrap();
        let k = knee_trajectory_si(&g, &robot, 3).unwrap();
        // the shared boundary sample is written once: 3 + 2 + 2 points
        assert_eq!(k.points.len(), 7);
        let ts = (0.9f64 / 9.81).sqrt();
        let last = k.points.last().unwrap();
        // 3 strides of T = 1 time unit: 3 √(l/g) s, to the nanosecond
        assert_eq!(
            last.time_from_start.as_nanos(),
            (3.0 * ts * 1e9).round() as i64
        );
        // efforts: moment × m g l
        let mgl = 30.0 * 9.81 * 0.9;
        assert!((k.points[1].effort[0] - 2.0 * mgl).abs() < 1e-9 * mgl);
        // velocity at the middle sample: central difference (0.1 − 0.1) / …
        assert_eq!(k.points[1].velocities[0], 0.0);
        // one-sided at the start: (0.3 − 0.1) / (0.5 √(l/g)) rad/s
        assert!((k.points[0].velocities[0] - 0.2 / (0.5 * ts)).abs() < 1e-12);
        let ns: Vec<i64> = k
            .points
            .iter()
            .map(|p| p.time_from_start.as_nanos())
            .collect();
        assert!(ns.windows(2).all(|w| w[1] > w[0]), "{ns:?}");
    }

    #[test]
    fn work_limits_name_the_parameter() {
        let p = NodeParams {
            max_intervals: 300,
            max_starts: 4,
            max_jobs: 6,
            ..NodeParams::default()
        };
        let check = |r: OptimizeGaitRequest, needles: &[&str]| {
            let e = build_spec(&p, &r).unwrap_err().to_string();
            for n in needles {
                assert!(e.contains(n), "`{n}` not in: {e}");
            }
        };
        check(
            OptimizeGaitRequest {
                intervals: 301,
                ..req()
            },
            &["`intervals` = 301", "300", "max_intervals"],
        );
        check(
            OptimizeGaitRequest {
                intervals: 100,
                options: "double_intervals = 2000".into(),
                ..req()
            },
            &["double_intervals", "max_intervals"],
        );
        check(
            OptimizeGaitRequest { starts: 5, ..req() },
            &["`starts` = 5", "max_starts"],
        );
        // auto: 3 structures × 3 starts = 9 > 6
        check(
            OptimizeGaitRequest {
                structure: "auto".into(),
                starts: 3,
                ..req()
            },
            &["structures × starts", "= 9", "max_jobs"],
        );
        // a structure named 2000 times is one structure: 1 × 4 jobs
        let many = vec!["\"s1 d s2 d\""; 2000].join(", ");
        let r = OptimizeGaitRequest {
            structure: "auto".into(),
            starts: 4,
            options: format!("auto_structures = [{many}]"),
            ..req()
        };
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.auto_structures.len(), 1);
        assert_eq!(s.structures().len() * s.solver.starts, 4);
        // at the limits: accepted
        let s = build_spec(
            &p,
            &OptimizeGaitRequest {
                intervals: 300,
                starts: 4,
                structure: "s1 d s2 d".into(),
                ..req()
            },
        )
        .unwrap();
        assert_eq!((s.solver.intervals, s.solver.starts), (300, 4));
    }

    #[test]
    fn sizes_are_capped_and_echoes_cut() {
        let p = NodeParams::default();
        let t0 = std::time::Instant::now();
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                model: "x".repeat(4 << 20),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(t0.elapsed() < std::time::Duration::from_millis(100));
        assert!(e.contains("`model`") && e.contains("4194304 bytes"), "{e}");
        assert!(e.len() < 200, "{}", e.len());
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                options: "#".repeat(70_000),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`options`") && e.contains("max_request_bytes"),
            "{e}"
        );
        // a long bad value inside options is echoed, then cut
        let e = build_spec(
            &p,
            &OptimizeGaitRequest {
                options: format!("model = \"{}\"", "w".repeat(60_000)),
                ..req()
            },
        )
        .unwrap_err()
        .to_string();
        // (the spec's own error already quotes only the start of the value)
        assert!(e.len() < 1000, "{} bytes: {}", e.len(), &e[..200]);
        let cut = truncate_message(&e.repeat(20), MAX_MESSAGE_BYTES);
        assert!(cut.len() <= MAX_MESSAGE_BYTES + 40, "{}", cut.len());
        assert!(cut.contains("bytes cut"), "{cut}");
        let m = crate::msgs::OptimizeGaitResponse::failure("invalid_request", e).message;
        assert!(m.len() <= MAX_MESSAGE_BYTES + 40);
        // short messages and multi-byte text survive
        assert_eq!(truncate_message("abc", 10), "abc");
        let t = truncate_message(&"é×".repeat(1000), 101);
        assert!(t.contains("bytes cut"));
    }

    /// Property-based fuzzing of request decoding and validation: whatever
    /// the request, `build_spec` returns (no panic), an error names a field
    /// (in backticks), and an accepted spec is within the node's limits.
    mod fuzz {
        use super::*;
        use proptest::prelude::*;

        /// Names an error may cite: request fields, spec fields (and their
        /// TOML aliases), `request` and the job count.
        const FIELDS: &[&str] = &[
            "model",
            "cost",
            "speed",
            "stride_length",
            "max_leg_force",
            "structure",
            "intervals",
            "starts",
            "seed",
            "options",
            "request",
            "structures × starts",
            "max_leg_length",
            "auto_structures",
            "double_intervals",
            "smoothing",
            "b1",
            "b2",
            "beta",
            "g",
            "g_constant",
            "f0",
            "vmax",
            "curvature",
            "force_velocity",
            "max_knee_moment",
            "min_leg_length",
            "force_rate_max",
            "force_accel_max",
            "force_regularization",
            "symmetric",
            "min_stance_time",
            "max_iterations",
            "time_limit_s",
            "meta",
            "stiffness",
            "kind",
            "F_max",
            "fmax",
            "l_max",
            "lmax",
            "epsilon",
        ];

        fn names_a_field(msg: &str) -> bool {
            // "`name`" for one of FIELDS, or serde's "unknown field `x`" /
            // "missing field `x`", which name the offending key itself
            FIELDS.iter().any(|f| msg.contains(&format!("`{f}`")))
                || msg.contains("unknown field `")
                || msg.contains("missing field `")
        }

        fn float() -> impl Strategy<Value = f64> {
            prop_oneof![
                Just(0.0),
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(f64::NEG_INFINITY),
                Just(f64::MIN_POSITIVE / 2.0),
                Just(1e300),
                Just(-0.0),
                0.01f64..12.0,
                any::<f64>(),
            ]
        }

        fn word() -> impl Strategy<Value = String> {
            prop_oneof![
                Just(String::new()),
                Just("telescoping".to_string()),
                Just("kneed".to_string()),
                Just("springy-kneed".to_string()),
                Just("work".to_string()),
                Just("0.9*work + 0.1*force-power".to_string()),
                Just("1e400*work".to_string()),
                Just("auto".to_string()),
                Just("s1 d s2 d".to_string()),
                Just("s2 d s2 f".to_string()),
                Just("s1 s1 s1".to_string()),
                "[a-z0-9 .*+-]{0,24}",
                "\\PC{0,12}",
                (1usize..400).prop_map(|n| "q".repeat(n)),
            ]
        }

        fn toml_value() -> impl Strategy<Value = String> {
            prop_oneof![
                float().prop_map(|f| format!("{f:?}").replace("NaN", "nan")),
                any::<i64>().prop_map(|i| i.to_string()),
                Just("true".to_string()),
                Just("\"auto\"".to_string()),
                Just("\"s1 f s2 f\"".to_string()),
                word().prop_map(|w| format!("{w:?}")),
                Just("[]".to_string()),
                Just("[\"s1 d s2 d\", \"s1 d s2 d\", \"f s1 d s2\"]".to_string()),
                Just("{ kind = \"springy-telescoping\", stiffness = 16 }".to_string()),
                Just("{ kind = \"kneed\", stifness = 1 }".to_string()),
                Just("{ name = \"x\" }".to_string()),
                Just("[1, \"a\"]".to_string()),
            ]
        }

        fn options() -> impl Strategy<Value = String> {
            let key = prop_oneof![
                proptest::sample::select(FIELDS).prop_map(str::to_string),
                "[a-z_]{1,10}",
            ];
            prop_oneof![
                3 => proptest::collection::vec((key, toml_value()), 0..5).prop_map(|kv| {
                    kv.into_iter()
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join("\n")
                }),
                1 => "\\PC{0,40}",
                1 => "[=\\[\\]{}\"a-z0-9 \n]{0,40}",
            ]
        }

        fn request() -> impl Strategy<Value = OptimizeGaitRequest> {
            (
                (word(), word(), word()),
                (float(), float(), float()),
                (
                    prop_oneof![Just(0u32), 1u32..3000, any::<u32>()],
                    prop_oneof![Just(0u32), 1u32..300, any::<u32>()],
                    prop_oneof![Just(0u64), any::<u64>()],
                ),
                options(),
            )
                .prop_map(
                    |(
                        (model, cost, structure),
                        (speed, stride_length, max_leg_force),
                        (intervals, starts, seed),
                        options,
                    )| {
                        OptimizeGaitRequest {
                            model,
                            cost,
                            speed,
                            stride_length,
                            max_leg_force,
                            structure,
                            intervals,
                            starts,
                            seed,
                            options,
                        }
                    },
                )
        }

        fn check_one(p: &NodeParams, r: &OptimizeGaitRequest) -> Result<(), TestCaseError> {
            match build_spec(p, r) {
                Ok(s) => {
                    prop_assert!(s.solver.intervals <= p.max_intervals as usize);
                    prop_assert!(s.double_stance_intervals() <= p.max_intervals as usize);
                    prop_assert!(s.solver.starts <= p.max_starts as usize);
                    prop_assert!(s.structures().len() * s.solver.starts <= p.max_jobs as usize);
                    prop_assert!(s.validate().is_ok());
                }
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(names_a_field(&m), "error names no field: {m}");
                    let cut = crate::msgs::OptimizeGaitResponse::failure("x", m).message;
                    prop_assert!(cut.len() <= MAX_MESSAGE_BYTES + 40);
                }
            }
            Ok(())
        }

        proptest! {
            #![proptest_config(ProptestConfig {
                cases: 4000,
                failure_persistence: Some(Box::new(
                    proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
                )),
                // deterministic unless PROPTEST_RNG_SEED asks for another seed
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(0x6a17_0b7e),
            chosen => chosen,
        },
        ..ProptestConfig::default()
            })]

            #[test]
            fn any_request_is_answered_with_a_named_field(r in request()) {
                check_one(&NodeParams::default(), &r)?;
            }

            #[test]
            fn speeds_and_strides_near_valid_requests(
                speed in float(), stride in float(), options in options(),
                limit in 4u32..2000, jobs in 1u32..64,
            ) {
                let p = NodeParams { max_intervals: limit, max_jobs: jobs, ..NodeParams::default() };
                let r = OptimizeGaitRequest {
                    speed, stride_length: stride, options, ..Default::default()
                };
                check_one(&p, &r)?;
            }
        }

        /// Failures found by the fuzzer, kept as regression cases.
        #[test]
        fn regressions() {
            let p = NodeParams::default();
            for r in [
                OptimizeGaitRequest {
                    options: "auto_structures = []".into(),
                    ..req()
                },
                OptimizeGaitRequest {
                    speed: f64::MIN_POSITIVE / 2.0,
                    ..req()
                },
            ] {
                check_one(&p, &r).unwrap();
            }
        }
    }
}
