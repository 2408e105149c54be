//! Result files: JSON (the full [`Solution`]), CSV (the samples) and an SVG
//! plot (COM path y(x) and leg forces against t).

use crate::model::ModelKind;
use crate::search::Solution;
use crate::solution::Gait;
use anyhow::{Context, Result};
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

/// Write the sampled trajectories as CSV, one row per sample and one column
/// per non-empty [`crate::solution::Samples::columns`] array.
pub fn write_csv(gait: &Gait, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
    // every non-empty sample array (knee columns only for kneed legs)
    let cols: Vec<(&str, &Vec<f64>)> = gait
        .samples
        .columns()
        .into_iter()
        .filter(|(_, v)| !v.is_empty())
        .collect();
    w.write_record(cols.iter().map(|(name, _)| *name))?;
    for i in 0..gait.samples.t.len() {
        w.write_record(cols.iter().map(|(_, v)| format!("{:.10e}", v[i])))?;
    }
    w.flush()?;
    Ok(())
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
