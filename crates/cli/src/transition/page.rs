//! The transition's HTML page: a summary table and one SVG of three
//! panels (body height over distance, leg forces and forward speed over
//! time), each showing the gait left, the transition and the gait joined
//! end to end. Self-contained: no script, no network. On a narrow screen
//! the figure scrolls sideways rather than shrink its text below 11 px.

use gaitopt::search::Solution;
use gaitopt::solution::Samples;
use gaitopt::transition::Transition;
use plotters::prelude::*;

/// The gait left (grey), the transition (colour), the gait joined (grey).
const GAIT: RGBColor = RGBColor(150, 150, 150);
const LEG: [RGBColor; 2] = [RGBColor(200, 40, 40), RGBColor(30, 130, 60)];
const BODY: RGBColor = RGBColor(30, 80, 200);

/// One series: samples, shifted by (dt, dx), drawn in `colour`.
struct Piece<'a> {
    s: &'a Samples,
    dt: f64,
    dx: f64,
    transition: bool,
}

/// The page of transition `t` from `a` to `b`.
pub fn page(t: &Transition, a: &Solution, b: &Solution) -> anyhow::Result<String> {
    let svg = plot(t, a, b)?;
    let row = |k: &str, v: String| format!("<tr><th scope=\"row\">{k}</th><td>{v}</td></tr>\n");
    let gait = |s: &Solution| {
        format!(
            "{} (<code>{}</code>), V = {:.4} √(gl), D = {:.4} l, {:.6} m g l per stride",
            s.gait.gait_class, s.gait.structure, s.speed, s.stride_length, s.gait.metabolic_cost
        )
    };
    let mut table = String::new();
    table += &row("from", gait(a));
    table += &row("to", gait(b));
    table += &row(
        "transition",
        format!(
            "{} stride(s) of <code>{}</code>, {:.4} l in {:.4} √(l/g)",
            t.strides, t.structure, t.distance, t.duration
        ),
    );
    table += &row(
        "metabolic cost",
        format!(
            "{:.6} m g l in all ({}), cost of transport {:.5}",
            t.metabolic_cost, t.cost_formulation, t.cost_of_transport
        ),
    );
    table += &row(
        "work",
        format!("W⁺ {:.6}, W⁻ {:.6} m g l", t.positive_work, t.negative_work),
    );
    table += &row(
        "checks",
        format!(
            "ends off the gaits' states by {:.1e}; re-integrated defect {:.1e} l",
            t.boundary_error, t.resimulation.max_defect
        ),
    );
    let title = format!(
        "Transition {} → {}: V {:.3} → {:.3}",
        a.gait.gait_class, b.gait.gait_class, a.speed, b.speed
    );
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
<meta name=\"generator\" content=\"gaitopt {}\">\n<title>{title}</title>\n<style>\n\
body{{font-family:system-ui,sans-serif;margin:1rem auto;max-width:960px;padding:0 .75rem;color:#222}}\n\
table{{border-collapse:collapse;margin:1rem 0}}th,td{{text-align:left;padding:.25rem .6rem;border-bottom:1px solid #ddd;vertical-align:top}}\n\
figure{{margin:0;overflow-x:auto}}svg{{width:100%;min-width:720px;height:auto}}\n</style>\n</head>\n<body>\n\
<h1>{title}</h1>\n<p>Non-dimensional: lengths in leg lengths l, times in √(l/g), forces in body weights m g. \
Grey: one stride of the gait left (before 0) and of the gait joined (after the transition).</p>\n\
<table>\n{table}</table>\n<figure>\n{svg}\n<figcaption>Body height over distance (footfalls marked), leg forces \
and forward speed over time.</figcaption>\n</figure>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION"),
    ))
}

/// The three panels as one SVG element.
fn plot(t: &Transition, a: &Solution, b: &Solution) -> anyhow::Result<String> {
    let (sa, sb) = (&a.gait.samples, &b.gait.samples);
    let pieces = [
        Piece {
            s: sa,
            dt: -a.period,
            dx: -a.stride_length,
            transition: false,
        },
        Piece {
            s: &t.samples,
            dt: 0.0,
            dx: 0.0,
            transition: true,
        },
        Piece {
            s: sb,
            dt: t.duration,
            dx: t.distance,
            transition: false,
        },
    ];
    let range = |f: &dyn Fn(&Piece) -> Vec<f64>| {
        let v: Vec<f64> = pieces.iter().flat_map(f).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.08 * (hi - lo).max(1e-3);
        (lo - pad)..(hi + pad)
    };
    let xs = (-a.stride_length)..(t.distance + b.stride_length);
    let ts = (-a.period)..(t.duration + b.period);
    let ys = range(&|p| p.s.y.clone());
    let fs = 0.0..range(&|p| {
        [&p.s.leg_force_1, &p.s.leg_force_2]
            .iter()
            .flat_map(|v| v.iter().copied())
            .collect()
    })
    .end;
    let vs = range(&|p| p.s.vx.clone());
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (960, 900)).into_drawing_area();
        root.fill(&WHITE)?;
        let areas = root.split_evenly((3, 1));
        let chart = |area,
                     caption: &str,
                     x: std::ops::Range<f64>,
                     y: std::ops::Range<f64>,
                     xd: &str,
                     yd: &str|
         -> anyhow::Result<_> {
            let mut c = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(64)
                .build_cartesian_2d(x, y)?;
            c.configure_mesh()
                .x_desc(xd)
                .y_desc(yd)
                .label_style(("sans-serif", 15))
                .draw()?;
            Ok(c)
        };
        let mut c = chart(&areas[0], "body height", xs, ys.clone(), "x (l)", "y (l)")?;
        for p in &pieces {
            let colour = if p.transition { BODY } else { GAIT };
            c.draw_series(LineSeries::new(
                p.s.x.iter().zip(&p.s.y).map(|(x, y)| (x + p.dx, *y)),
                colour.stroke_width(2),
            ))?;
        }
        let foot_y = ys.start + 0.02 * (ys.end - ys.start);
        c.draw_series(
            t.footfalls
                .iter()
                .map(|f| TriangleMarker::new((f.x, foot_y), 6, LEG[f.leg.min(1)].filled())),
        )?;
        let mut c = chart(
            &areas[1],
            "leg forces",
            ts.clone(),
            fs,
            "t (√(l/g))",
            "F (m g)",
        )?;
        for p in &pieces {
            for (leg, f) in [&p.s.leg_force_1, &p.s.leg_force_2].into_iter().enumerate() {
                let colour = if p.transition { LEG[leg] } else { GAIT };
                c.draw_series(LineSeries::new(
                    p.s.t.iter().zip(f).map(|(t, f)| (t + p.dt, *f)),
                    colour.stroke_width(2),
                ))?;
            }
        }
        let mut c = chart(
            &areas[2],
            "forward speed",
            ts,
            vs,
            "t (√(l/g))",
            "ẋ (√(g l))",
        )?;
        for p in &pieces {
            let colour = if p.transition { BODY } else { GAIT };
            c.draw_series(LineSeries::new(
                p.s.t.iter().zip(&p.s.vx).map(|(t, v)| (t + p.dt, *v)),
                colour.stroke_width(2),
            ))?;
        }
        root.present()?;
    }
    // the page's SVG keeps its aspect ratio at any width
    Ok(buf.replacen(
        "<svg ",
        "<svg role=\"img\" aria-label=\"the transition's body height, leg forces and forward speed\" viewBox=\"0 0 960 900\" ",
        1,
    ))
}
