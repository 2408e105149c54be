//! The SVG files of a sweep: the phase diagram, the cost-of-transport
//! curves and the optimal-stride curve, drawn with plotters.

use super::contours::phase_layers;
use super::labels::place_labels;
use super::pieces::Polyline;
use super::style::{axis_label, class_letter, Rgb};
use super::sweep_table::{Point, SweepTable};
use super::PlotError;
use crate::stride_fit::{PowerLaw, HUMAN_STRIDE};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.display().to_string(),
        message: format!("{e:?}"),
    }
}

/// Cell edges of grid values: midpoints between neighbours, half a step
/// beyond the ends (a single value gets ±0.5, or ±5 % of itself).
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let h = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
        return vec![v[0] - h, v[0] + h];
    }
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - (v[1] - v[0]) / 2.0);
    for w in v.windows(2) {
        e.push((w[0] + w[1]) / 2.0);
    }
    e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
    e
}

/// Write the plots of sweep directory `dir` into `dir/plots/`; returns the
/// files written (none when the grid has no varied axis) and notes on what
/// was skipped and why.
pub fn write_plots(dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>), PlotError> {
    let st = SweepTable::load(dir)?;
    let out = dir.join("plots");
    std::fs::create_dir_all(&out).map_err(|e| PlotError::Draw {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;
    let mut written = Vec::new();
    let mut notes = Vec::new();
    let fields = &st.fields;
    match st.varied.len() {
        0 => notes.push("no varied axis: nothing to plot".into()),
        1 => {
            let k = st.varied[0];
            let pts: Vec<&Point> = st.table.points.values().collect();
            let f = out.join("cot.svg");
            cot_curves(&f, &fields[k], k, &pts)?;
            written.push(f);
            if st.table.has_stride {
                let f = out.join("stride.svg");
                let bounds = st.manifest.base_spec.stride.bounds();
                let fits = stride_fits(k, &pts, bounds);
                stride_curve(&f, &fields[k], k, &pts, &fits)?;
                written.push(f);
                if fields[k] == "speed" && !fits.is_empty() {
                    let f = out.join("stride_fit.json");
                    write_fits(&f, &fits)?;
                    written.push(f);
                }
            } else {
                notes.push(
                    "`optimal_stride_length` is empty (not a free-stride sweep): no optimal-stride plot".into(),
                );
            }
        }
        _ => {
            let (kx, ky) = st.plane().expect("two varied axes");
            let (slices, note) = st.slices();
            notes.extend(note);
            let xs = &st.manifest.grid.axes[kx].values;
            let ys = &st.manifest.grid.axes[ky].values;
            for s in &slices {
                let grid = st.slice_grid(s);
                let f = out.join(format!("{}.svg", s.name));
                phase_diagram(&f, (&fields[kx], xs), (&fields[ky], ys), &grid, &s.title)?;
                written.push(f);
            }
        }
    }
    Ok((written, notes))
}

/// The phase diagram with iso-COT contours and the walk–run boundary.
fn phase_diagram(
    path: &Path,
    (fx, xs): (&str, &[f64]),
    (fy, ys): (&str, &[f64]),
    grid: &[Option<&Point>],
    subtitle: &str,
) -> Result<(), PlotError> {
    let de = draw_err(path);
    let (ex, ey) = (edges(xs), edges(ys));
    let ny = ys.len();
    let root = SVGBackend::new(path, (980, 680)).into_drawing_area();
    root.fill(&WHITE).map_err(&de)?;
    let (left, right) = root.split_horizontally(740);
    let caption = if subtitle.is_empty() {
        "Winning gait class, iso-cost-of-transport contours".to_string()
    } else {
        format!("Winning gait class, iso-COT contours ({subtitle})")
    };
    let mut chart = ChartBuilder::on(&left)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(&de)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(axis_label(fx))
        .y_desc(axis_label(fy))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(&de)?;
    let mut classes: BTreeSet<String> = BTreeSet::new();
    let mut any_failed = false;
    let mut cells = Vec::new();
    let (mut ties, mut any_tie) = (Vec::new(), false);
    for i in 0..xs.len() {
        for j in 0..ny {
            let Some(p) = grid[i * ny + j] else { continue };
            let fill = match &p.winner_class {
                Some(c) => {
                    classes.insert(c.clone());
                    colour(c).mix(0.55).filled()
                }
                None => {
                    any_failed = true;
                    RGBColor(235, 235, 235).filled()
                }
            };
            cells.push(Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                fill,
            ));
            // a tie: the lower-right half in the tied class's colour, as
            // the HTML map draws it
            if let Some(t) = p.tied_class() {
                classes.insert(t.to_string());
                any_tie = true;
                ties.push(Polygon::new(
                    vec![(ex[i + 1], ey[j + 1]), (ex[i + 1], ey[j]), (ex[i], ey[j])],
                    colour(t).mix(0.55).filled(),
                ));
            }
        }
    }
    chart.draw_series(cells).map_err(&de)?;
    chart.draw_series(ties).map_err(&de)?;
    draw_letters(&chart, &left, (&ex, &ey), grid).map_err(&de)?;
    let layers = phase_layers(xs, ys, grid);
    let grey = RGBColor(60, 60, 60);
    draw_contours(&chart, &left, &layers.contours, grey).map_err(&de)?;
    chart
        .draw_series(
            layers
                .boundary
                .iter()
                .map(|s| PathElement::new(vec![s[0], s[1]], BLACK.stroke_width(3))),
        )
        .map_err(&de)?;

    // the legend, beside the chart
    let font = ("sans-serif", 14).into_font();
    let mut y = 60;
    right
        .draw(&Text::new("gait class", (10, y - 25), font.clone()))
        .map_err(&de)?;
    // one legend entry: a filled swatch or a line sample, then its label
    let swatch = |y: i32, style: ShapeStyle, label: &str| -> Result<(), PlotError> {
        right
            .draw(&Rectangle::new([(10, y - 8), (28, y + 8)], style))
            .map_err(&de)?;
        right
            .draw(&Text::new(label.to_string(), (36, y - 7), font.clone()))
            .map_err(&de)?;
        Ok(())
    };
    let line = |y: i32, style: ShapeStyle, label: &str| -> Result<(), PlotError> {
        right
            .draw(&PathElement::new(vec![(10, y), (28, y)], style))
            .map_err(&de)?;
        right
            .draw(&Text::new(label.to_string(), (36, y - 7), font.clone()))
            .map_err(&de)?;
        Ok(())
    };
    for c in &classes {
        swatch(y, colour(c).mix(0.55).filled(), c)?;
        right
            .draw(&Text::new(class_letter(c), (19, y), centred(11.0, BLACK)))
            .map_err(&de)?;
        y += 26;
    }
    if any_failed {
        swatch(y, RGBColor(235, 235, 235).filled(), "no converged gait")?;
        y += 26;
    }
    if any_tie {
        right
            .draw(&Text::new(
                "split cell: a tie (within max(2e-5, 0.05 %)),",
                (10, y - 7),
                ("sans-serif", 11).into_font(),
            ))
            .map_err(&de)?;
        right
            .draw(&Text::new(
                "winner upper left, tied class lower right",
                (10, y + 7),
                ("sans-serif", 11).into_font(),
            ))
            .map_err(&de)?;
        y += 30;
    }
    y += 14;
    line(y, grey.stroke_width(1), "iso-COT (labelled)")?;
    y += 26;
    line(y, BLACK.stroke_width(3), "walk–run boundary")?;
    right
        .draw(&Text::new(
            "(cheapest walk = cheapest run)",
            (36, y + 10),
            ("sans-serif", 11).into_font(),
        ))
        .map_err(&de)?;
    root.present().map_err(&de)?;
    Ok(())
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;
type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// A contour level as its label reads: 0.05, 0.002, 5e-6.
fn level_text(level: f64) -> String {
    if level != 0.0 && level.abs() < 1e-3 {
        format!("{level:.0e}")
    } else {
        format!("{level}")
    }
}

/// A centred text style.
fn centred(size: f64, colour: RGBColor) -> TextStyle<'static> {
    ("sans-serif", size)
        .into_font()
        .color(&colour)
        .pos(Pos::new(HPos::Center, VPos::Center))
}

/// The class letter of each cell ([`class_letter`]) at its centre, where
/// the cell is big enough to hold it.
fn draw_letters(
    chart: &Chart,
    area: &Area,
    (ex, ey): (&[f64], &[f64]),
    grid: &[Option<&Point>],
) -> DrawResult {
    let ny = ey.len() - 1;
    for i in 0..ex.len() - 1 {
        for j in 0..ny {
            let Some(c) = grid[i * ny + j].and_then(|p| p.winner_class.as_deref()) else {
                continue;
            };
            let (a, b) = (
                chart.backend_coord(&(ex[i], ey[j])),
                chart.backend_coord(&(ex[i + 1], ey[j + 1])),
            );
            if (b.0 - a.0).abs() < 16 || (b.1 - a.1).abs() < 13 {
                continue;
            }
            let at = ((a.0 + b.0) / 2, (a.1 + b.1) / 2);
            area.draw(&Text::new(
                class_letter(c),
                at,
                centred(11.0, RGBColor(29, 35, 48)),
            ))?;
        }
    }
    Ok(())
}

/// The iso-COT contours, each piece a path, and a label on every piece
/// long enough to carry one ([`place_labels`]), on a white box.
fn draw_contours(
    chart: &Chart,
    area: &Area,
    contours: &[(f64, Vec<Polyline>)],
    grey: RGBColor,
) -> DrawResult {
    let mut pieces = Vec::new();
    let mut texts = Vec::new();
    for (level, ps) in contours {
        for p in ps {
            chart
                .plotting_area()
                .draw(&PathElement::new(p.clone(), grey.stroke_width(1)))?;
            let px: Vec<(f64, f64)> = p
                .iter()
                .map(|q| {
                    let b = chart.backend_coord(q);
                    (b.0 as f64, b.1 as f64)
                })
                .collect();
            pieces.push(px);
            texts.push(level_text(*level));
        }
    }
    // sans-serif at 11 px: about 6.2 px per character, 13 px tall
    let sizes: Vec<(f64, f64)> = texts
        .iter()
        .map(|t| (6.2 * t.chars().count() as f64 + 4.0, 13.0))
        .collect();
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let bounds = (
        (xr.start as f64, yr.start as f64),
        (xr.end as f64, yr.end as f64),
    );
    let px = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    for ((t, size), placed) in texts
        .iter()
        .zip(&sizes)
        .zip(place_labels(&pieces, &sizes, bounds, 2.0))
    {
        let Some(placed) = placed else { continue };
        if placed.off_line() {
            // moved off a crowded line: a leader back to its point on it
            let end = placed.label.edge_towards(placed.anchor);
            area.draw(&PathElement::new(
                vec![px(placed.anchor), px(end)],
                grey.stroke_width(1),
            ))?;
            area.draw(&Circle::new(px(placed.anchor), 2, grey.filled()))?;
        }
        let at = placed.label.at;
        let (hw, hh) = (size.0 / 2.0, size.1 / 2.0);
        let corner = |dx: f64, dy: f64| px((at.0 + dx, at.1 + dy));
        area.draw(&Rectangle::new(
            [corner(-hw, -hh), corner(hw, hh)],
            WHITE.mix(0.85).filled(),
        ))?;
        area.draw(&Text::new(t.clone(), corner(0.0, 0.0), centred(11.0, grey)))?;
    }
    Ok(())
}

fn range_of(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// Cost of transport against the single varied axis, one curve per class.
fn cot_curves(path: &Path, field: &str, k: usize, pts: &[&Point]) -> Result<(), PlotError> {
    let de = draw_err(path);
    let mut by_class: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for p in pts {
        for (c, v) in &p.class_cot {
            by_class
                .entry(c.clone())
                .or_default()
                .push((p.values[k], *v));
        }
    }
    for v in by_class.values_mut() {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let (x0, x1) = range_of(pts.iter().map(|p| p.values[k]));
    let (y0, y1) = range_of(by_class.values().flatten().map(|q| q.1));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&de)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Cost of transport per gait class (cheapest structure of each class)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&de)?;
    chart
        .configure_mesh()
        .x_desc(axis_label(field))
        .y_desc("cost of transport (metabolic cost / (weight × distance))")
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(&de)?;
    for (c, v) in &by_class {
        let col = colour(c);
        chart
            .draw_series(LineSeries::new(v.iter().copied(), col.stroke_width(2)))
            .map_err(&de)?
            .label(c.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        chart
            .draw_series(v.iter().map(|&q| Circle::new(q, 3, col.filled())))
            .map_err(&de)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(&de)?;
    root.present().map_err(&de)?;
    Ok(())
}

/// Per winning gait class, the power law D = c V^e fitted to its optimal
/// strides, leaving out strides at a bound of the free stride (within
/// 0.5 %: the bound set those, not the model).
fn stride_fits(k: usize, pts: &[&Point], bounds: Option<(f64, f64)>) -> Vec<(String, PowerLaw)> {
    let at_bound =
        |d: f64| bounds.is_some_and(|(lo, hi)| d <= lo * (1.0 + 5e-3) || d >= hi * (1.0 - 5e-3));
    let mut by_class: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for p in pts {
        if let (Some(d), Some(c)) = (p.winner_stride, &p.winner_class) {
            if !at_bound(d) {
                by_class
                    .entry(c.clone())
                    .or_default()
                    .push((p.values[k], d));
            }
        }
    }
    by_class
        .into_iter()
        .filter_map(|(c, q)| PowerLaw::fit(&q).map(|f| (c, f)))
        .collect()
}

/// `plots/stride_fit.json`: each class's fit and the human law.
fn write_fits(path: &Path, fits: &[(String, PowerLaw)]) -> Result<(), PlotError> {
    let body = serde_json::json!({
        "law": "D = coefficient * V^exponent (leg lengths; V in sqrt(g l)), least squares on (ln V, ln D), strides at a bound left out",
        "classes": fits.iter().map(|(c, f)| (c.clone(), *f)).collect::<BTreeMap<_, _>>(),
        "human": { "coefficient": HUMAN_STRIDE.coefficient, "exponent": HUMAN_STRIDE.exponent, "source": "Alexander, D = 2.5 V^0.6" },
    });
    std::fs::write(
        path,
        serde_json::to_string_pretty(&body).unwrap_or_default() + "\n",
    )
    .map_err(|e| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The winner's (optimal) stride length against the single varied axis,
/// each point coloured by the winner's class; against speed also each
/// class's fitted power law (solid) and the human law (dashed).
fn stride_curve(
    path: &Path,
    field: &str,
    k: usize,
    pts: &[&Point],
    fits: &[(String, PowerLaw)],
) -> Result<(), PlotError> {
    let de = draw_err(path);
    let mut q: Vec<(f64, f64, String)> = pts
        .iter()
        .filter_map(|p| {
            Some((
                p.values[k],
                p.winner_stride?,
                p.winner_class.clone().unwrap_or_default(),
            ))
        })
        .collect();
    q.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x0, x1) = range_of(pts.iter().map(|p| p.values[k]));
    let speed = field == "speed";
    let human: Vec<(f64, f64)> = if speed {
        (0..=60)
            .map(|i| x0 + (x1 - x0) * i as f64 / 60.0)
            .filter(|v| *v > 0.0)
            .map(|v| (v, HUMAN_STRIDE.at(v)))
            .collect()
    } else {
        Vec::new()
    };
    let (y0, y1) = range_of(q.iter().map(|p| p.1).chain(human.iter().map(|p| p.1)));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&de)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Optimal stride length (winning gait)", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&de)?;
    chart
        .configure_mesh()
        .x_desc(axis_label(field))
        .y_desc(axis_label("stride_length"))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(&de)?;
    chart
        .draw_series(LineSeries::new(
            q.iter().map(|p| (p.0, p.1)),
            BLACK.stroke_width(1),
        ))
        .map_err(&de)?;
    if !human.is_empty() {
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(human, 6, 4, grey.stroke_width(2)))
            .map_err(&de)?
            .label(format!("human: {HUMAN_STRIDE} (Alexander)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], grey.stroke_width(2))
            });
    }
    let classes: BTreeSet<String> = q.iter().map(|p| p.2.clone()).collect();
    for c in classes {
        let col = colour(&c);
        let fit = fits
            .iter()
            .find(|f| f.0 == c)
            .map(|f| f.1)
            .filter(|_| speed);
        let label = match fit {
            Some(f) => format!("{c}: fit {f} ({} points)", f.points),
            None => c.clone(),
        };
        chart
            .draw_series(
                q.iter()
                    .filter(|p| p.2 == c)
                    .map(|p| Circle::new((p.0, p.1), 4, col.filled())),
            )
            .map_err(&de)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, col.filled()));
        if let Some(f) = fit {
            let vs: Vec<f64> = q.iter().filter(|p| p.2 == c).map(|p| p.0).collect();
            let (a, b) = vs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            let line = (0..=40)
                .map(|i| a + (b - a) * i as f64 / 40.0)
                .map(|v| (v, f.at(v)));
            chart
                .draw_series(LineSeries::new(line, col.stroke_width(2)))
                .map_err(&de)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(&de)?;
    root.present().map_err(&de)?;
    Ok(())
}

/// The class colour as plotters draws it.
fn colour(class: &str) -> RGBColor {
    let Rgb(r, g, b) = super::style::class_colour(class);
    RGBColor(r, g, b)
}
