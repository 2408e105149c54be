//! The HTML map of a sweep directory: one self-contained
//! page (`crates/cli/assets/sweep.{html,js}`, data inlined) with the phase diagram over
//! the sweep's first two varied axes (or the cost-of-transport curves of a
//! one-axis sweep), and one gait-viewer page per point with a gait file,
//! which the map shows in an embedded frame when a cell is clicked.
//!
//! Why per-point pages rather than every gait inlined in the map: a gait
//! JSON is 30–50 kB at 60 intervals, so a 336-point map would be a 10–17 MB
//! page before it drew anything; a point page is the ordinary viewer page
//! (it also works alone, with its plots and units), and a frame loads it
//! from `file://` with no fetch (which Chromium refuses on `file://`).
//!
//! The cells, iso-COT contours and walk–run boundary come from
//! [`gaitopt_sweep::plot`], the same numbers as `plots/phase.svg`.

use super::{html_escape, page_from_json_text, script_safe_json, ViewError, PAGE_CSS};
use gaitopt_sweep::journal::point_id;
use gaitopt_sweep::order::snake;
use gaitopt_sweep::plot::{
    class_colour, class_letter, field_unit, phase_layers, PlotError, Point, Polyline, Segment,
    StructureRow, SweepTable,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

const SWEEP_PAGE: &str = include_str!("../../assets/sweep.html");
const SWEEP_JS: &str = include_str!("../../assets/sweep.js");

/// Gait classes in legend order, with what each means (by the actual phases
/// of the optimum, `gaitopt::gait::classify`).
pub const CLASSES: [(&str, &str); 8] = [
    (
        "walk",
        "no flight; the body vaults over the stance leg, highest at mid-stance (with or without double support)",
    ),
    (
        "pendular_run",
        "the phases of a run, but each stance a vault on a straight leg, the body highest at mid-stance (Srinivasan & Ruina 2006)",
    ),
    (
        "run",
        "alternating single stances separated by two flights (s1 f s2 f), bouncing: the leg compresses, the body lowest near mid-stance",
    ),
    (
        "grounded_run",
        "alternating single stances, no flight and no double support, the body lowest at mid-stance",
    ),
    (
        "skip",
        "both single stances back to back, then one flight (s1 s2 f)",
    ),
    (
        "gallop",
        "double support and a flight in one stride, the same leg always leading (f s1 d s2)",
    ),
    (
        "hop",
        "both legs together: double stance and flight only",
    ),
    ("other", "any other sequence of phases"),
];

/// Gait-file problems listed one by one before the rest are summarised.
const MAX_LISTED_PROBLEMS: usize = 5;

/// One axis of the page.
#[derive(Debug, Serialize)]
struct AxisData {
    field: String,
    /// Symbol and unit, e.g. `V` and `√(g l)`.
    symbol: Option<&'static str>,
    unit: Option<&'static str>,
    values: Vec<f64>,
}

#[derive(Debug, Serialize)]
struct ClassInfo {
    name: &'static str,
    colour: String,
    /// The letter marking its cells ([`class_letter`]).
    letter: &'static str,
    description: &'static str,
}

#[derive(Debug, Serialize)]
struct PointData {
    id: String,
    values: Vec<f64>,
    /// Index of the winning row, if any structure converged.
    winner: Option<usize>,
    /// Index of the converged row of least exact metabolic cost
    /// ([`gaitopt_sweep::plot::Point::least_exact_cost`]).
    least_exact: Option<usize>,
    rows: Vec<StructureRow>,
    /// The point's viewer page, relative to the map.
    page: Option<String>,
    /// Why there is no page although a structure won (missing or bad gait file).
    gait_problem: Option<String>,
}

#[derive(Debug, Serialize)]
struct Contour {
    level: f64,
    /// Its connected pieces, each a polyline of (x, y).
    pieces: Vec<Polyline>,
}

#[derive(Debug, Serialize)]
struct SliceData {
    title: String,
    /// `cells[i * ny + j]`: index into `points`, or None (no row).
    cells: Vec<Option<usize>>,
    contours: Vec<Contour>,
    boundary: Vec<Segment>,
}

#[derive(Debug, Serialize)]
struct Missing {
    id: String,
    values: Vec<f64>,
}

#[derive(Debug, Serialize)]
struct MapData {
    title: String,
    version: &'static str,
    dir: String,
    model: String,
    cost: String,
    intervals: usize,
    structures: Vec<String>,
    shard: Option<String>,
    axes: Vec<AxisData>,
    /// (x, y) axis indices of a phase diagram.
    plane: Option<(usize, usize)>,
    /// The axis of a one-axis sweep.
    curve_axis: Option<usize>,
    /// Whether the winners carry an optimal stride length (free stride).
    free_stride: bool,
    /// Bounds [D_min, D_max] of a free stride length (l).
    stride_bounds: Option<(f64, f64)>,
    classes: Vec<ClassInfo>,
    points: Vec<PointData>,
    slices: Vec<SliceData>,
    missing: Vec<Missing>,
    problems: Vec<String>,
}

/// The pages of a sweep map.
#[derive(Debug)]
pub struct SweepPages {
    /// The map page.
    pub map: String,
    /// Per-point viewer pages: (path relative to the map's directory, HTML).
    pub points: Vec<(PathBuf, String)>,
    /// What the page also shows as problems (missing points or gait files),
    /// for the command to print as warnings.
    pub warnings: Vec<String>,
}

fn plot_err(dir: &Path, e: PlotError) -> ViewError {
    match e {
        PlotError::Manifest(m) => ViewError::BadManifest(dir.to_path_buf(), m.to_string()),
        PlotError::Table { path, message } => ViewError::BadTable(PathBuf::from(path), message),
        PlotError::Draw { path, message } => ViewError::BadTable(PathBuf::from(path), message),
    }
}

/// Ids (and values) of the grid points this directory should hold: its
/// shard's part of the snake order, or the whole grid.
fn expected_points(st: &SweepTable) -> Vec<(String, Vec<f64>)> {
    let grid = &st.manifest.grid;
    let order = snake(&grid.shape());
    let [lo, hi] = st.manifest.positions;
    let range = if st.manifest.shard.is_some_and(|s| s.count > 1) && lo <= hi && hi <= order.len() {
        lo..hi
    } else {
        0..order.len()
    };
    order[range]
        .iter()
        .map(|idx| (point_id(grid.linear(idx)), grid.values(idx)))
        .collect()
}

/// Build the map of sweep directory `dir`; point pages are named
/// `points_dir/<id>.html` (relative to the map). A missing or bad manifest
/// or a corrupt `points.csv` is an error naming the file; missing points
/// and missing or bad gait files are shown in the page (and returned as
/// warnings).
#[allow(clippy::too_many_lines)] // 205 lines: the map data in one pass, still to be split
pub fn sweep_pages(dir: &Path, points_dir: &Path) -> Result<SweepPages, ViewError> {
    let st = SweepTable::load(dir).map_err(|e| plot_err(dir, e))?;
    let man = &st.manifest;
    let mut problems = Vec::new();
    let mut point_pages = Vec::new();
    let mut gait_problems = Vec::new();
    let mut points = Vec::new();
    let mut pos_of = std::collections::HashMap::new();
    for p in st.table.points.values() {
        let winner = p.rows.iter().position(|r| r.winner && r.converged());
        let (page, gait_problem) = match winner {
            None => (None, None),
            Some(_) => match point_page(dir, p) {
                Ok(html) => {
                    let rel = points_dir.join(format!("{}.html", p.id));
                    let link = rel.to_string_lossy().replace('\\', "/");
                    point_pages.push((rel, html));
                    (Some(link), None)
                }
                Err(e) => {
                    gait_problems.push(format!("point {}: {e}", p.id));
                    (None, Some(e.to_string()))
                }
            },
        };
        pos_of.insert(p.id.clone(), points.len());
        points.push(PointData {
            id: p.id.clone(),
            values: p.values.clone(),
            winner,
            least_exact: p.least_exact_cost(),
            rows: p.rows.clone(),
            page,
            gait_problem,
        });
    }
    // one line per point for a few, one summary for many (a directory
    // copied without its gaits/ must not bury the page in warnings)
    let gaits = dir.join("gaits");
    if gait_problems.len() > MAX_LISTED_PROBLEMS || !gait_problems.is_empty() && !gaits.is_dir() {
        let n = gait_problems.len();
        let why = if gaits.is_dir() {
            "their files in gaits/ are missing or unreadable".to_string()
        } else {
            "gaits/ does not exist (a sweep directory copied without its gaits)".to_string()
        };
        gait_problems.truncate(if gaits.is_dir() {
            MAX_LISTED_PROBLEMS
        } else {
            0
        });
        gait_problems.push(format!(
            "{n} points in all have no gait page: {why}; their table numbers are shown, only the animation is not"
        ));
    }
    problems.extend(gait_problems);
    let expected = expected_points(&st);
    let missing: Vec<Missing> = expected
        .into_iter()
        .filter(|(id, _)| !st.table.points.contains_key(id))
        .map(|(id, values)| Missing { id, values })
        .collect();
    if !missing.is_empty() {
        let shown: Vec<&str> = missing.iter().take(8).map(|m| m.id.as_str()).collect();
        problems.push(format!(
            "{} of {} grid points have no row in points.csv (a shard not merged, or a sweep cut short: `gaitopt sweep --resume` or `sweep merge` completes it): {}{}",
            missing.len(),
            missing.len() + points.len() - st.off_grid.len(),
            shown.join(", "),
            if missing.len() > shown.len() { ", …" } else { "" }
        ));
    }
    if !st.off_grid.is_empty() {
        problems.push(format!(
            "{} points of points.csv are not on the manifest's grid: {}",
            st.off_grid.len(),
            st.off_grid.join(", ")
        ));
    }
    let failed = points.iter().filter(|p| p.winner.is_none()).count();
    if failed > 0 {
        problems.push(format!(
            "{failed} point(s) where no structure converged (hatched grey in the map)"
        ));
    }
    let (slices, note) = st.slices();
    problems.extend(note);
    let slice_data = match st.plane() {
        None => Vec::new(),
        Some((kx, ky)) => {
            let xs = &man.grid.axes[kx].values;
            let ys = &man.grid.axes[ky].values;
            slices
                .iter()
                .map(|s| {
                    let grid: Vec<Option<&Point>> = st.slice_grid(s);
                    let layers = phase_layers(xs, ys, &grid);
                    SliceData {
                        title: s.title.clone(),
                        cells: grid
                            .iter()
                            .map(|p| p.and_then(|p| pos_of.get(&p.id).copied()))
                            .collect(),
                        contours: layers
                            .contours
                            .into_iter()
                            .map(|(level, pieces)| Contour { level, pieces })
                            .collect(),
                        boundary: layers.boundary,
                    }
                })
                .collect()
        }
    };
    let base = &man.base_spec;
    let model = serde_json::to_value(base.model)
        .ok()
        .and_then(|m| {
            let kind = m.get("kind")?.as_str()?.to_string();
            Some(match m.get("stiffness").and_then(|k| k.as_f64()) {
                Some(k) => format!("{kind}, k = {k}"),
                None => kind,
            })
        })
        .unwrap_or_else(|| "?".into());
    let cost = serde_json::to_value(&base.cost.expr)
        .ok()
        .map(|c| match c {
            serde_json::Value::String(s) => s,
            other => other.to_string(),
        })
        .unwrap_or_default();
    let dir_name = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    let data = MapData {
        title: format!("sweep {dir_name}: {model}, {cost} cost"),
        version: env!("CARGO_PKG_VERSION"),
        dir: dir_name.clone(),
        model,
        cost,
        intervals: base.solver.intervals,
        structures: man.structures.clone(),
        shard: man
            .shard
            .filter(|s| s.count > 1)
            .map(|s| format!("{}/{}", s.index, s.count)),
        axes: man
            .grid
            .axes
            .iter()
            .map(|a| {
                let (symbol, unit) = field_unit(&a.field).unzip();
                AxisData {
                    field: a.field.clone(),
                    symbol,
                    unit,
                    values: a.values.clone(),
                }
            })
            .collect(),
        plane: st.plane(),
        curve_axis: (st.varied.len() == 1).then(|| st.varied[0]),
        free_stride: st.table.has_stride,
        stride_bounds: st
            .table
            .has_stride
            .then(|| base.stride.bounds().unwrap_or((f64::NAN, f64::NAN))),
        classes: CLASSES
            .iter()
            .map(|(name, description)| ClassInfo {
                name,
                colour: class_colour(name).hex(),
                letter: class_letter(name),
                description,
            })
            .collect(),
        points,
        slices: slice_data,
        missing,
        problems: problems.clone(),
    };
    let json = serde_json::to_string(&data)
        .map_err(|e| ViewError::BadTable(dir.join("points.csv"), format!("cannot encode: {e}")))?;
    let map = super::fill(
        SWEEP_PAGE,
        &[
            ("TITLE", &html_escape(&data.title)),
            ("VERSION", env!("CARGO_PKG_VERSION")),
            ("CSS", PAGE_CSS),
            ("JS", &format!("{}\n{SWEEP_JS}", super::LEGIBLE_JS)),
            ("DATA", &script_safe_json(&json)),
        ],
    );
    Ok(SweepPages {
        map,
        points: point_pages,
        warnings: problems,
    })
}

/// The viewer page of a point's winning gait, `dir/gaits/<id>.json`,
/// checked to be the gait of that point's winner.
/// Its problems name the file relative to the sweep directory
/// (`gaits/<id>.json`): the page may be read on another machine.
fn point_page(dir: &Path, p: &Point) -> Result<String, ViewError> {
    let path = gaitopt_sweep::gait_path(dir, &p.id);
    let shown = path.strip_prefix(dir).unwrap_or(&path).to_path_buf();
    let text = std::fs::read_to_string(&path).map_err(|e| ViewError::Read(shown.clone(), e))?;
    page_from_json_text(&text, &shown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_class_has_a_description_and_a_distinct_colour() {
        let colours: std::collections::BTreeSet<String> =
            CLASSES.iter().map(|(c, _)| class_colour(c).hex()).collect();
        assert_eq!(colours.len(), CLASSES.len());
        for c in [
            "walk",
            "pendular_run",
            "run",
            "grounded_run",
            "skip",
            "gallop",
            "hop",
            "other",
        ] {
            assert!(CLASSES.iter().any(|(n, _)| *n == c), "{c}");
        }
    }
}
