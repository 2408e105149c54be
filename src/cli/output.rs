//! Result files: JSON (the full [`Solution`]), CSV (the samples) and an SVG
//! plot (COM path y(x) and leg forces against t).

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

/// Write the sampled trajectories as CSV, one row per sample.
pub fn write_csv(gait: &Gait, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
    w.write_record([
        "t",
        "x",
        "y",
        "vx",
        "vy",
        "leg_force_1",
        "leg_force_2",
        "leg_length_1",
        "leg_length_2",
    ])?;
    let s = &gait.samples;
    for i in 0..s.t.len() {
        let row = [
            s.t[i],
            s.x[i],
            s.y[i],
            s.vx[i],
            s.vy[i],
            s.leg_force_1[i],
            s.leg_force_2[i],
            s.leg_length_1[i],
            s.leg_length_2[i],
        ];
        w.write_record(row.iter().map(|v| format!("{v:.10e}")))?;
    }
    w.flush()?;
    Ok(())
}

/// Plot the COM path y(x) and both leg forces against time as SVG.
pub fn write_plot(gait: &Gait, title: &str, path: &Path) -> Result<()> {
    ensure_parent(path)?;
    let root = SVGBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(360);
    let s = &gait.samples;
    let xmin = s.x.iter().cloned().fold(f64::INFINITY, f64::min);
    let xmax = s.x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let ymin = s.y.iter().cloned().fold(f64::INFINITY, f64::min);
    let ymax = s.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.1 * (ymax - ymin).max(0.02);
    let mut c = ChartBuilder::on(&top)
        .caption(format!("{title}: centre-of-mass path"), ("sans-serif", 18))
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
    let fmax = s
        .leg_force_1
        .iter()
        .chain(&s.leg_force_2)
        .cloned()
        .fold(0.0, f64::max)
        .max(1e-3);
    let mut c = ChartBuilder::on(&bottom)
        .caption("leg forces", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..tmax, 0.0..(1.1 * fmax))?;
    c.configure_mesh()
        .x_desc("t (√(l/g))")
        .y_desc("F (body weights)")
        .draw()?;
    for (f, color, name) in [
        (&s.leg_force_1, RED, "leg 1"),
        (&s.leg_force_2, GREEN, "leg 2"),
    ] {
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
    root.present()?;
    Ok(())
}
