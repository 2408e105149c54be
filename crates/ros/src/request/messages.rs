//! A [`Solution`] → the published messages: the `GaitTrajectory` and the
//! knee `JointTrajectory` (non-dimensional, or in SI for a robot).

use crate::msgs::{
    GaitPhase, GaitTrajectory, Header, JointTrajectory, JointTrajectoryPoint, RosDuration, Time,
};
use gaitopt::search::Solution;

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
        cost_formulation: g.cost_formulation.to_string(),
        cost_smoothing: g.cost_smoothing,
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

/// The knee angular velocity α̇ of `leg` at sample `i`, non-dimensional:
/// −2 l̇ / sin(α/2) ([`gaitopt::model::knee_velocity`]), with the rate
/// l̇ = ((x − x_c) ẋ + y ẏ) / l from the solved state, never a difference of
/// samples. sin(α/2) is the solved moment's own, −2M/F (regularised as the
/// model is, so that M α̇ = F l̇), or where the leg carries no force the
/// model's regularised sine at its default ε. 0 in swing. Near a straight
/// leg the regularisation makes α̇ differ from the derivative of the
/// published angle 2 acos l, as the model's moment does.
pub fn knee_velocity_at(traj: &GaitTrajectory, leg: usize, i: usize) -> f64 {
    let (lens, forces, moments) = if leg == 0 {
        (&traj.leg_length_1, &traj.leg_force_1, &traj.knee_moment_1)
    } else {
        (&traj.leg_length_2, &traj.leg_force_2, &traj.knee_moment_2)
    };
    let at = |v: &Vec<f64>| v.get(i).copied();
    let (Some(l), Some(x), Some(y), Some(vx), Some(vy), Some(&xc)) = (
        at(lens),
        at(&traj.x),
        at(&traj.y),
        at(&traj.vx),
        at(&traj.vy),
        traj.foot_positions.get(leg),
    ) else {
        return 0.0;
    };
    if l <= 0.0 {
        return 0.0;
    }
    // the contact point: x_c, or x_c ± D for a stance wrapping the stride end
    let d = traj.stride_length;
    let dx = [x - xc, x - xc - d, x - xc + d]
        .into_iter()
        .min_by(|a, b| (a.hypot(y) - l).abs().total_cmp(&(b.hypot(y) - l).abs()))
        .unwrap_or(x - xc);
    let ldot = (dx * vx + y * vy) / l;
    let (f, m) = (at(forces).unwrap_or(0.0), at(moments).unwrap_or(0.0));
    // where the leg carries no force the moment tells nothing: the model's
    // regularised sine at its default ε (the message does not carry ε)
    let sin_half = if f > 1e-9 && m != 0.0 {
        -2.0 * m / f
    } else {
        gaitopt::model::knee_sin(l, gaitopt::model::DEFAULT_KNEE_REGULARIZATION)
    };
    gaitopt::model::knee_velocity(ldot, sin_half)
}

/// The knee `JointTrajectory` of a gait message in SI units for `robot`,
/// spanning `strides` strides (parameter `strides`), or `None` unless it has
/// knee samples. `time_from_start` is t·√(l/g) s (stride k shifted by k·T),
/// positions are knee angles in rad, velocities their time derivative in rad/s
/// (from each sample's solved state, [`knee_velocity_at`]),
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
    let velocities: Vec<[f64; 2]> = (0..n)
        .map(|i| [0, 1].map(|leg| knee_velocity_at(traj, leg, i) / time_s))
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
    fn knee_velocity_is_the_time_derivative_of_the_knee_angle() {
        // leg 1 on a foot at 0 under a body moving level at 0.8 from
        // x = −0.4: l = |(x, 0.9)|, α = 2 acos(l), M = −(F/2) sin(α/2)
        let (y, v) = (0.9, 0.8);
        let x = |t: f64| -0.4 + v * t;
        let len = |t: f64| x(t).hypot(y);
        let ts = [0.0, 0.25, 0.5, 0.75, 1.0];
        let g = GaitTrajectory {
            period: 1.0,
            stride_length: 0.8,
            foot_positions: vec![0.0, 0.4],
            t: ts.to_vec(),
            x: ts.iter().map(|&t| x(t)).collect(),
            y: vec![y; 5],
            vx: vec![v; 5],
            vy: vec![0.0; 5],
            leg_force_1: vec![1.2; 5],
            leg_force_2: vec![0.0; 5],
            leg_length_1: ts.iter().map(|&t| len(t)).collect(),
            leg_length_2: vec![0.0; 5],
            knee_angle_1: ts.iter().map(|&t| 2.0 * len(t).acos()).collect(),
            knee_angle_2: vec![0.0; 5],
            knee_moment_1: ts
                .iter()
                .map(|&t| -0.6 * (1.0 - len(t).powi(2)).sqrt())
                .collect(),
            knee_moment_2: vec![0.0; 5],
            ..Default::default()
        };
        let robot = gaitopt_sweep::reference::units::Robot::new(0.9, 30.0, 9.81).unwrap();
        let k = knee_trajectory_si(&g, &robot, 1).unwrap();
        let time_s = robot.time_s();
        for (p, &t) in k.points.iter().zip(&ts) {
            let h = 1e-6;
            let fd = (2.0 * len(t + h).acos() - 2.0 * len(t - h).acos()) / (2.0 * h);
            assert!(
                (p.velocities[0] - fd / time_s).abs() < 1e-6 * (1.0 + fd.abs()),
                "t = {t}: {} vs {} rad/s",
                p.velocities[0],
                fd / time_s
            );
            // the leg in swing has no knee velocity
            assert_eq!(p.velocities[1], 0.0);
        }
        // the knee bends while the leg shortens to mid-stance, then straightens
        assert!(k.points[0].velocities[0] > 0.0 && k.points[4].velocities[0] < 0.0);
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
        // no body state in this message: no knee velocity to compute
        assert!(k.points.iter().all(|p| p.velocities == vec![0.0, 0.0]));
        let ns: Vec<i64> = k
            .points
            .iter()
            .map(|p| p.time_from_start.as_nanos())
            .collect();
        assert!(ns.windows(2).all(|w| w[1] > w[0]), "{ns:?}");
    }
}
