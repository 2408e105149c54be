//! Result files: JSON (the full [`Solution`]), CSV (the samples) and an SVG
//! plot (COM path y(x) and leg forces against t); with a robot, SI copies in
//! a `units` block (JSON) and unit-suffixed columns (CSV).

use anyhow::{Context, Result};
use gaitopt::model::ModelKind;
use gaitopt::search::Solution;
use gaitopt::solution::Gait;
use gaitopt_sweep::reference::units::Robot;
use plotters::prelude::*;
use std::path::Path;

fn ensure_parent(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("creating directory {}", dir.display()))?;
        }
    }
    Ok(())
}

/// Write the whole solution as pretty JSON.
pub fn write_json(solution: &Solution, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    let text = serde_json::to_string_pretty(solution)?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Write any JSON document (used for failure records).
pub fn write_value(value: &serde_json::Value, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    std::fs::write(path, serde_json::to_string_pretty(value)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// Plot the COM path y(x) and both leg forces against time as SVG; springy
/// models add leg force against leg compression, kneed models the knee moments.
pub fn write_plot(sol: &Solution, title: &str, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    let gait = &sol.gait;
    let kind = sol.spec.model.kind;
    let springy = matches!(
        kind,
        ModelKind::SpringyTelescoping | ModelKind::SpringyKneed
    );
    let kneed = !gait.samples.knee_moment_1.is_empty();
    let panels = 2 + springy as u32 + kneed as u32;
    let root = SVGBackend::new(path, (900, 330 * panels + 30)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((panels as usize, 1));
    let s = &gait.samples;
    let fold = |v: &[f64], init: f64, f: fn(f64, f64) -> f64| v.iter().cloned().fold(init, f);
    let (xmin, xmax) = (
        fold(&s.x, f64::INFINITY, f64::min),
        fold(&s.x, f64::NEG_INFINITY, f64::max),
    );
    let (ymin, ymax) = (
        fold(&s.y, f64::INFINITY, f64::min),
        fold(&s.y, f64::NEG_INFINITY, f64::max),
    );
    let pad = 0.1 * (ymax - ymin).max(0.02);
    let mut c = ChartBuilder::on(&areas[0])
        .caption(
            format!("{title}: centre-of-mass path ({})", gait.structure),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(xmin..xmax, (ymin - pad)..(ymax + pad))?;
    c.configure_mesh()
        .x_desc("x (leg lengths)")
        .y_desc("y (leg lengths)")
        .draw()?;
    c.draw_series(LineSeries::new(
        s.x.iter().zip(&s.y).map(|(a, b)| (*a, *b)),
        BLUE.stroke_width(2),
    ))?;
    let tmax = s.t.last().copied().unwrap_or(1.0);
    let fmax = fold(&s.leg_force_1, 0.0, f64::max)
        .max(fold(&s.leg_force_2, 0.0, f64::max))
        .max(1e-3);
    let legs = [
        (&s.leg_force_1, &s.leg_length_1, RED, "leg 1"),
        (&s.leg_force_2, &s.leg_length_2, GREEN, "leg 2"),
    ];
    let mut c = ChartBuilder::on(&areas[1])
        .caption("leg forces", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..tmax, 0.0..(1.1 * fmax))?;
    c.configure_mesh()
        .x_desc("t (√(l/g))")
        .y_desc("F (body weights)")
        .draw()?;
    for (f, _, color, name) in legs {
        c.draw_series(LineSeries::new(
            s.t.iter().zip(f.iter()).map(|(a, b)| (*a, *b)),
            color.stroke_width(2),
        ))?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()?;
    let mut next = 2;
    if springy {
        // leg force against leg compression 1 − l (stance samples only)
        let comp: Vec<Vec<(f64, f64)>> = legs
            .iter()
            .map(|(f, l, _, _)| {
                f.iter()
                    .zip(l.iter())
                    .filter(|(_, l)| **l > 0.0)
                    .map(|(f, l)| (1.0 - l, *f))
                    .collect()
            })
            .collect();
        let cmax = comp.iter().flatten().map(|p| p.0).fold(1e-3, f64::max);
        let mut c = ChartBuilder::on(&areas[next])
            .caption("leg force against leg compression", ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..(1.05 * cmax), 0.0..(1.1 * fmax))?;
        c.configure_mesh()
            .x_desc("1 − l (leg lengths)")
            .y_desc("F (body weights)")
            .draw()?;
        for (pts, (_, _, color, _)) in comp.into_iter().zip(legs) {
            c.draw_series(pts.into_iter().map(|p| Circle::new(p, 2, color.filled())))?;
        }
        next += 1;
    }
    if kneed {
        let mm = [&s.knee_moment_1, &s.knee_moment_2];
        let lo = mm
            .iter()
            .map(|v| fold(v, 0.0, f64::min))
            .fold(0.0, f64::min);
        let hi = mm
            .iter()
            .map(|v| fold(v, 0.0, f64::max))
            .fold(1e-3, f64::max);
        let mut c = ChartBuilder::on(&areas[next])
            .caption("knee moments", ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..tmax, (1.1 * lo)..(1.1 * hi))?;
        c.configure_mesh()
            .x_desc("t (√(l/g))")
            .y_desc("M (m g l)")
            .draw()?;
        for (m, (_, _, color, _)) in mm.into_iter().zip(legs) {
            c.draw_series(LineSeries::new(
                s.t.iter().zip(m.iter()).map(|(a, b)| (*a, *b)),
                color.stroke_width(2),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}

/// Note stored with every SI copy: what the other values are.
pub const NONDIM_NOTE: &str = "every value outside `units` is non-dimensional: lengths in leg \
lengths l, times in √(l/g), speeds in √(g l), forces in body weights m g, moments and work in \
m g l; `units` holds the robot, the scale factors (SI = non-dimensional × scale) and SI copies";

/// Whether `cost_model` is a work (so its cost per stride is in joules).
fn cost_is_work(cost_model: &str) -> bool {
    cost_model.trim() == "work"
}

/// The SI sample columns of a gait: (name with unit, values). Times in s,
/// positions and lengths in m, velocities in m/s, forces in N, knee angles
/// in rad, knee moments in N·m; knee columns only for kneed legs.
pub fn si_columns(gait: &Gait, robot: &Robot) -> Vec<(&'static str, Vec<f64>)> {
    let s = &gait.samples;
    let sc = robot.scales();
    let scale = |v: &Vec<f64>, k: f64| v.iter().map(|x| x * k).collect::<Vec<f64>>();
    let mut cols = vec![
        ("t_s", scale(&s.t, sc.time_s)),
        ("x_m", scale(&s.x, sc.length_m)),
        ("y_m", scale(&s.y, sc.length_m)),
        ("vx_mps", scale(&s.vx, sc.velocity_mps)),
        ("vy_mps", scale(&s.vy, sc.velocity_mps)),
        ("leg_force_1_n", scale(&s.leg_force_1, sc.force_n)),
        ("leg_force_2_n", scale(&s.leg_force_2, sc.force_n)),
        ("leg_length_1_m", scale(&s.leg_length_1, sc.length_m)),
        ("leg_length_2_m", scale(&s.leg_length_2, sc.length_m)),
    ];
    if !s.knee_moment_1.is_empty() {
        cols.push(("knee_angle_1_rad", s.knee_angle_1.clone()));
        cols.push(("knee_angle_2_rad", s.knee_angle_2.clone()));
        cols.push(("knee_moment_1_nm", scale(&s.knee_moment_1, sc.moment_nm)));
        cols.push(("knee_moment_2_nm", scale(&s.knee_moment_2, sc.moment_nm)));
    }
    cols
}

/// The `units` block of a solution for `robot`: the robot, the scale
/// factors and SI copies of the key outputs and the sample columns.
pub fn units_block(sol: &Solution, robot: &Robot) -> serde_json::Value {
    let g = &sol.gait;
    let sc = robot.scales();
    let mut key = serde_json::json!({
        "speed_mps": sol.speed * sc.velocity_mps,
        "stride_length_m": sol.stride_length * sc.length_m,
        "period_s": sol.period * sc.time_s,
        "positive_work_j": g.positive_work * sc.work_j,
        "negative_work_j": g.negative_work * sc.work_j,
        "mean_positive_power_w": g.positive_work / sol.period * sc.power_w,
        "peak_leg_force_n": g.peak_leg_force * sc.force_n,
        "foot_positions_m": [g.foot_positions[0] * sc.length_m, g.foot_positions[1] * sc.length_m],
        "phases": g.phases.iter().map(|p| serde_json::json!({
            "kind": p.kind,
            "start_s": p.start * sc.time_s,
            "duration_s": p.duration * sc.time_s,
        })).collect::<Vec<_>>(),
    });
    if cost_is_work(&sol.cost_model) {
        key["metabolic_cost_j"] = serde_json::json!(g.metabolic_cost * sc.work_j);
        // W / (m g D): the same number in any units
        key["cost_of_transport"] = serde_json::json!(g.cost_of_transport);
    } else {
        key["cost_note"] = serde_json::json!(format!(
            "cost model `{}` is not a work: its cost and cost of transport have no SI unit and are given non-dimensional only",
            sol.cost_model
        ));
    }
    if !g.samples.knee_moment_1.is_empty() {
        let peak = g
            .samples
            .knee_moment_1
            .iter()
            .chain(&g.samples.knee_moment_2)
            .fold(0.0f64, |m, x| m.max(x.abs()));
        key["peak_knee_moment_nm"] = serde_json::json!(peak * sc.moment_nm);
    }
    let samples: serde_json::Map<String, serde_json::Value> = si_columns(g, robot)
        .into_iter()
        .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({
        "system": "si",
        "note": NONDIM_NOTE,
        "robot": robot,
        "scales": sc,
        "values": key,
        "samples": samples,
    })
}

/// Write the solution as pretty JSON; with a robot, add the `units` block
/// (the non-dimensional fields are unchanged).
pub fn write_json_units(solution: &Solution, robot: Option<&Robot>, path: &Path) -> Result<()> {
    let Some(robot) = robot else {
        return write_json(solution, path);
    };
    let mut v = serde_json::to_value(solution)?;
    if let Some(o) = v.as_object_mut() {
        o.insert("units".into(), units_block(solution, robot));
    }
    write_value(&v, path)
}

/// Write the sampled trajectories as CSV, one row per sample and one column
/// per non-empty [`gaitopt::solution::Samples::columns`] array (knee columns
/// only for kneed legs); with a robot, the SI columns (unit-suffixed names)
/// follow the non-dimensional ones.
pub fn write_csv_units(gait: &Gait, robot: Option<&Robot>, path: &Path) -> Result<()> {
    let si = robot.map(|r| si_columns(gait, r)).unwrap_or_default();
    write_samples_csv(&gait.samples, &si, path)
}

/// Write `samples` as CSV, one row per sample: a column per non-empty
/// [`gaitopt::solution::Samples::columns`] array, then the `extra` columns
/// (as long as `t`).
pub fn write_samples_csv(
    samples: &gaitopt::solution::Samples,
    extra: &[(&str, Vec<f64>)],
    path: &Path,
) -> Result<()> {
    ensure_parent(path)?;
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
    let nd: Vec<(&str, &Vec<f64>)> = samples
        .columns()
        .into_iter()
        .filter(|(_, v)| !v.is_empty())
        .collect();
    w.write_record(
        nd.iter()
            .map(|(n, _)| *n)
            .chain(extra.iter().map(|(n, _)| *n)),
    )?;
    for i in 0..samples.t.len() {
        w.write_record(
            nd.iter()
                .map(|(_, v)| format!("{:.10e}", v[i]))
                .chain(extra.iter().map(|(_, v)| format!("{:.10e}", v[i]))),
        )?;
    }
    w.flush()?;
    Ok(())
}
