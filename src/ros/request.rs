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
use crate::search::Solution;
use crate::spec::{ProblemSpec, SpecError};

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
}

/// The spec that `req` asks for on a node with parameters `params`.
pub fn build_spec(
    params: &NodeParams,
    req: &OptimizeGaitRequest,
) -> Result<ProblemSpec, RequestError> {
    let mut t = params.default_problem_table();
    let mut set_str = |k: &str, v: &str| {
        if !v.trim().is_empty() {
            t.insert(k.into(), v.trim().to_string().into());
        }
    };
    set_str("model", &req.model);
    set_str("cost", &req.cost);
    set_str("structure", &req.structure);
    // 0 is "unset"; anything else (NaN and negatives included) is used and validated
    for (k, v) in [
        ("speed", req.speed),
        ("stride_length", req.stride_length),
        ("max_leg_force", req.max_leg_force),
    ] {
        if v != 0.0 {
            t.insert(k.into(), v.into());
        }
    }
    for (k, v) in [("intervals", req.intervals), ("starts", req.starts)] {
        if v != 0 {
            t.insert(k.into(), i64::from(v).into());
        }
    }
    if req.seed != 0 {
        let s = i64::try_from(req.seed).map_err(|_| RequestError::Field {
            field: "seed",
            value: req.seed.to_string(),
            allowed: format!("must be at most {}", i64::MAX),
        })?;
        t.insert("seed".into(), s.into());
    }
    if !req.options.trim().is_empty() {
        let opts: toml::Table = req
            .options
            .parse()
            .map_err(|e: toml::de::Error| RequestError::Options(one_line(&e.to_string())))?;
        for (k, v) in opts {
            t.insert(k, v);
        }
    }
    for (k, what) in [("speed", "V"), ("stride_length", "D")] {
        if !t.contains_key(k) {
            return Err(RequestError::Field {
                field: if k == "speed" { "speed" } else { "stride_length" },
                value: "0 (unset)".into(),
                allowed: format!(
                    "required: set {what} in (0, 10] in the request (the node has no default `{k}` parameter)"
                ),
            });
        }
    }
    let spec: ProblemSpec = toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| RequestError::Spec(one_line(&e.to_string())))?;
    spec.validate()?;
    Ok(spec)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Indices of the samples that remain when every phase boundary, which
/// [`crate::solution::Samples`] lists twice (left and right limit), is kept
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
        cost: g.cost,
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
        assert_eq!(s.intervals, 50); // options beat typed fields and defaults
        assert_eq!(s.starts, 2);
        assert_eq!((s.b1, s.b2, s.smoothing), (3.0, 2.0, 0.005));
        assert_eq!(s.structure, "s1 d s2 d".parse().unwrap());
        assert_eq!(s.max_leg_force, 3.0);
    }

    #[test]
    fn model_and_cost_strings_and_model_tables() {
        use crate::cost::TermKind;
        use crate::model::ModelKind;
        let p = NodeParams::default();
        let mut r = req();
        r.model = "kneed".into();
        r.cost = "0.9*work + 0.1*force-power".into();
        let s = build_spec(&p, &r).unwrap();
        assert_eq!(s.model.kind, ModelKind::Kneed);
        assert_eq!(
            s.cost.terms,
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
}
