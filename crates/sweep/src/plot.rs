//! Plots of a sweep directory (issue 8, item 7), as SVG with plotters:
//!
//! - `plots/phase.svg` (two or more varied axes): the phase diagram over the
//!   first two varied axes, each cell coloured by its winner's `gait_class`,
//!   with iso-cost-of-transport contours of the winning cost and the
//!   interpolated walk–run boundary (where the cheapest walk and the
//!   cheapest run or grounded run cost the same); one file per value of any
//!   further varied axis (`phase-<field>=<value>….svg`);
//! - `plots/cot.svg` (one varied axis): cost of transport against the axis,
//!   one curve per gait class (the cheapest structure of that class at each
//!   value);
//! - `plots/stride.svg` (one varied axis and a `stride_length` column that
//!   is not an axis, i.e. a free-stride sweep): the optimal stride length.
//!
//! The data come from `points.csv` read by column name, so columns another
//! part of the program adds are no obstacle. Contours are marching squares
//! ([`isolines`]) on the grid points, with linear interpolation along cell
//! edges, so a field that is linear in each cell is contoured exactly.

use super::{read_manifest, SweepError};
use plotters::prelude::*;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

/// Why the plots could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory is not a sweep (no or a bad `sweep.json`).
    #[error(transparent)]
    Manifest(#[from] SweepError),
    /// `points.csv` is missing or malformed; the message names the column.
    #[error("{path}: {message}")]
    Table {
        /// The table file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Drawing or writing an SVG failed.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The SVG file.
        path: String,
        /// The backend's error.
        message: String,
    },
}

/// A line segment between two points of the plane.
pub type Segment = [(f64, f64); 2];

/// Marching squares: the segments of the level set `z = level` of a field
/// sampled at the grid points `(xs[i], ys[j])`, `z[i * ys.len() + j]`. Each
/// crossing is interpolated linearly along its cell edge; cells with a NaN
/// corner are skipped (a point with no value leaves a hole, not a false
/// line). A saddle cell is resolved by the mean of its corners.
pub fn isolines(xs: &[f64], ys: &[f64], z: &[f64], level: f64) -> Vec<Segment> {
    let ny = ys.len();
    assert_eq!(
        z.len(),
        xs.len() * ny,
        "z must hold one value per grid point"
    );
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            cell_segments(xs, ys, z, level, (i, j), &mut out);
        }
    }
    out
}

/// The corners of cell (i, j), counter-clockwise from (i, j).
fn corners((i, j): (usize, usize)) -> [(usize, usize); 4] {
    [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
}

/// Whether all four corners of cell (i, j) have a finite value.
fn cell_finite(z: &[f64], ny: usize, cell: (usize, usize)) -> bool {
    corners(cell)
        .iter()
        .all(|&(a, b)| z[a * ny + b].is_finite())
}

/// Marching squares in one cell: its 0, 1 or 2 segments of `z = level`.
fn cell_segments(
    xs: &[f64],
    ys: &[f64],
    z: &[f64],
    level: f64,
    cell: (usize, usize),
    out: &mut Vec<Segment>,
) {
    let ny = ys.len();
    let c = corners(cell);
    let v: Vec<f64> = c.iter().map(|&(a, b)| z[a * ny + b]).collect();
    if v.iter().any(|x| !x.is_finite()) {
        return;
    }
    let above: Vec<bool> = v.iter().map(|&x| x >= level).collect();
    // the crossing on edge k (corner k to corner k + 1), if any
    let cross = |k: usize| -> Option<(f64, f64)> {
        let m = (k + 1) % 4;
        if above[k] == above[m] {
            return None;
        }
        // from the edge's lower grid index, so the two cells sharing an edge
        // compute its crossing bit for bit alike
        let (a, b) = if c[k] < c[m] { (k, m) } else { (m, k) };
        let t = (level - v[a]) / (v[b] - v[a]);
        let (p, q) = ((xs[c[a].0], ys[c[a].1]), (xs[c[b].0], ys[c[b].1]));
        Some((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)))
    };
    let e: Vec<Option<(f64, f64)>> = (0..4).map(cross).collect();
    let hits: Vec<(f64, f64)> = e.iter().flatten().copied().collect();
    match hits.len() {
        2 => out.push([hits[0], hits[1]]),
        4 => {
            // saddle: corners 0 and 2 on one side, 1 and 3 on the other
            let centre = v.iter().sum::<f64>() / 4.0 >= level;
            let [Some(e0), Some(e1), Some(e2), Some(e3)] = [e[0], e[1], e[2], e[3]] else {
                return;
            };
            if centre == above[0] {
                // corners 0 and 2 connect through the centre: cut off 1 and 3
                out.push([e0, e1]);
                out.push([e2, e3]);
            } else {
                out.push([e3, e0]);
                out.push([e1, e2]);
            }
        }
        _ => {}
    }
}

/// Gait classes of the walking family (vaulting over a stance leg).
pub const WALK_FAMILY: [&str; 1] = ["walk"];
/// Gait classes of the running family (bouncing on a stance leg).
pub const RUN_FAMILY: [&str; 2] = ["run", "grounded_run"];

/// The interpolated walk–run boundary. Where the four corners of a grid
/// cell all have both a converged walk and a converged run (`walk`, `run`:
/// per grid point the cheapest of each family, NaN where it has none), it is
/// the zero set of `walk − run`: where the linear interpolations of the two
/// costs cross. Elsewhere it is the line between the cells whose winners
/// belong to different families (`family`: −1 where a walk wins, +1 where a
/// run wins, NaN otherwise), i.e. the midpoints between them.
pub fn walk_run_boundary(
    xs: &[f64],
    ys: &[f64],
    walk: &[f64],
    run: &[f64],
    family: &[f64],
) -> Vec<Segment> {
    let ny = ys.len();
    let diff: Vec<f64> = walk.iter().zip(run).map(|(w, r)| w - r).collect();
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            let z = if cell_finite(&diff, ny, (i, j)) {
                &diff
            } else {
                family
            };
            cell_segments(xs, ys, z, 0.0, (i, j), &mut out);
        }
    }
    out
}

/// −1 for a class of the walking family, +1 for the running family, NaN
/// for any other (or none).
pub fn family_sign(class: Option<&str>) -> f64 {
    match class {
        Some(c) if WALK_FAMILY.contains(&c) => -1.0,
        Some(c) if RUN_FAMILY.contains(&c) => 1.0,
        _ => f64::NAN,
    }
}

/// About `n` round contour levels strictly inside (lo, hi): steps of 1, 2
/// or 5 times a power of ten.
pub fn nice_levels(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || n == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / n as f64;
    let e = raw.log10().floor() as i32;
    let p = 10f64.powi(e);
    // k·step rounded to the step's decimal digits, through an exact power of
    // ten, so labels read 0.15, not 0.15000000000000002
    let tidy = |x: f64| {
        let n = (x / p).round();
        if e < 0 {
            n / 10f64.powi(-e)
        } else {
            n * p
        }
    };
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let mut out = Vec::new();
    let mut k = (lo / step).floor() + 1.0;
    while k * step < hi {
        let v = tidy(k * step);
        if v > lo {
            out.push(v);
        }
        k += 1.0;
    }
    out
}

/// Contour levels for values in (lo, hi): [`nice_levels`] (about 8 evenly
/// spaced round levels), or, when the values span more than a factor 20 (a
/// soft-spring map, where a few costly corners would take every evenly
/// spaced level), the 1-2-5 sequence of each decade inside (lo, hi), so
/// every part of the map gets contours.
pub fn contour_levels(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > 20.0 * lo) {
        return nice_levels(lo, hi, 8);
    }
    let mut out = Vec::new();
    let mut e = lo.log10().floor() as i32;
    while 10f64.powi(e) < hi {
        for m in [1.0, 2.0, 5.0] {
            // m·10^e through an exact power of ten, so labels read 0.002
            let v = if e < 0 {
                m / 10f64.powi(-e)
            } else {
                m * 10f64.powi(e)
            };
            if v > lo && v < hi {
                out.push(v);
            }
        }
        e += 1;
    }
    out
}

/// Colour of a gait class (a fixed map so every plot agrees).
pub fn class_colour(class: &str) -> RGBColor {
    match class {
        "walk" => RGBColor(66, 133, 244),
        "run" => RGBColor(219, 68, 55),
        "grounded_run" => RGBColor(244, 160, 0),
        "skip" => RGBColor(15, 157, 88),
        "gallop" => RGBColor(142, 68, 173),
        "hop" => RGBColor(141, 85, 36),
        _ => RGBColor(150, 150, 150),
    }
}

/// Fields given in the paper's non-dimensional units (leg length, body
/// mass and g set to 1).
const NON_DIMENSIONAL: [&str; 19] = [
    "speed",
    "V",
    "stride_length",
    "stride",
    "D",
    "max_leg_force",
    "F_max",
    "fmax",
    "max_leg_length",
    "l_max",
    "lmax",
    "min_leg_length",
    "lmin",
    "stiffness",
    "k",
    "model.stiffness",
    "min_stance_time",
    "max_knee_moment",
    "vmax",
];

/// The paper's symbol and the unit of a field (non-dimensional: leg length
/// l, body mass m and g are 1), e.g. `speed` → (`V`, `√(g l)`).
pub fn field_unit(field: &str) -> Option<(&'static str, &'static str)> {
    Some(match field {
        "speed" | "V" => ("V", "√(g l)"),
        "stride_length" | "stride" | "D" => ("D", "l"),
        "max_leg_force" | "F_max" | "fmax" => ("F_max", "m g"),
        "max_leg_length" | "l_max" | "lmax" => ("l_max", "l"),
        "min_leg_length" | "lmin" => ("l_min", "l"),
        "stiffness" | "k" | "model.stiffness" => ("k", "m g / l"),
        "min_stance_time" => ("ε_t", "√(l/g)"),
        "max_knee_moment" => ("M_max", "m g l"),
        "vmax" => ("v_max", "√(g l)"),
        "force_rate_max" => ("Ḟ_max", "m g / √(l/g)"),
        _ => return None,
    })
}

/// Axis label of a field: its name, plus the unit convention where it applies.
pub fn axis_label(field: &str) -> String {
    if NON_DIMENSIONAL.contains(&field) {
        format!("{field} (non-dimensional: leg length, mass, g = 1)")
    } else {
        field.to_string()
    }
}

/// One row of `points.csv` (one structure at one point): the columns the
/// plots and the HTML map use.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct StructureRow {
    /// The structure, e.g. `s1 d s2 d`.
    pub structure: String,
    /// Gait class of its optimum by the actual phases (none if it failed).
    pub gait_class: Option<String>,
    /// `converged`, `acceptable`, or why not.
    pub status: String,
    /// The smoothed objective per stride (m g l).
    pub cost: Option<f64>,
    /// The exact metabolic cost b1 W⁺ + b2 W⁻ per stride (m g l).
    pub metabolic_cost: Option<f64>,
    /// Cost of transport (cost / (weight × D)).
    pub cost_of_transport: Option<f64>,
    /// Optimal stride length of a free-stride sweep (l).
    pub optimal_stride_length: Option<f64>,
    /// Whether the winning start was the warm (continuation) one.
    pub warm: bool,
    /// Whether this structure is the point's winner.
    pub winner: bool,
    /// The error of a failed solve.
    pub message: Option<String>,
}

impl StructureRow {
    /// Whether the solve converged (or ended acceptable).
    pub fn converged(&self) -> bool {
        self.status == "converged" || self.status == "acceptable"
    }
}

/// A grid point: its axis values and rows.
#[derive(Debug, Clone, Default)]
pub struct Point {
    /// Point id (`p` + row-major index).
    pub id: String,
    /// Axis values, in grid order.
    pub values: Vec<f64>,
    /// The winner's gait class (none if no structure converged).
    pub winner_class: Option<String>,
    /// The winner's cost of transport.
    pub winner_cot: Option<f64>,
    /// The winner's stride length, when the table has that column.
    pub winner_stride: Option<f64>,
    /// Per gait class, the cheapest cost of transport of any structure.
    pub class_cot: BTreeMap<String, f64>,
    /// Every structure's row, in table order.
    pub rows: Vec<StructureRow>,
}

impl Point {
    /// Index into [`Point::rows`] of the converged row of least *exact*
    /// metabolic cost. The winner is the row of least smoothed objective;
    /// where the two differ in gait class, the smoothing (ε of
    /// [P]± ≈ (±P + √(P² + ε²))/2) decided the ranking, which a map must
    /// show rather than hide (e.g. the springy k = 16 map, where the
    /// smoothing term is ~30× the exact cost).
    pub fn least_exact_cost(&self) -> Option<usize> {
        self.rows
            .iter()
            .enumerate()
            .filter(|(_, r)| r.converged())
            .filter_map(|(i, r)| r.metabolic_cost.filter(|c| c.is_finite()).map(|c| (i, c)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// The cheapest cost of transport over a family of classes (NaN if none).
    pub fn family_cot(&self, family: &[&str]) -> f64 {
        family
            .iter()
            .filter_map(|c| self.class_cot.get(*c).copied())
            .fold(f64::NAN, f64::min)
    }
}

fn table_err(path: &Path, message: impl Into<String>) -> PlotError {
    PlotError::Table {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// `points.csv` read into points by id.
#[derive(Debug, Clone)]
pub struct Table {
    /// The points, by id.
    pub points: BTreeMap<String, Point>,
    /// Whether any winner has a stride length column value (a free-stride sweep).
    pub has_stride: bool,
}

/// Read `points.csv` into points by id. `fields` are the grid's axis names.
/// A missing file, a missing column, a non-numeric number or a bad boolean
/// is an error naming the file, line and column.
pub fn read_table(path: &Path, fields: &[String]) -> Result<Table, PlotError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| table_err(path, e.to_string()))?;
    let head: Vec<String> = r
        .headers()
        .map_err(|e| table_err(path, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let col = |name: &str| -> Result<usize, PlotError> {
        head.iter()
            .position(|h| h == name)
            .ok_or_else(|| table_err(path, format!("no `{name}` column")))
    };
    let (pid, structure, class, status, cost, metabolic, cot, warm, win) = (
        col("point_id")?,
        col("structure")?,
        col("gait_class")?,
        col("status")?,
        col("cost")?,
        col("metabolic_cost")?,
        col("cost_of_transport")?,
        col("warm")?,
        col("winner")?,
    );
    let message = head.iter().position(|h| h == "message");
    let axes: Vec<usize> = fields.iter().map(|f| col(f)).collect::<Result<_, _>>()?;
    // a free-stride sweep's optimal D (or a stride_length column that is not
    // an axis)
    let stride = head
        .iter()
        .position(|h| h == "optimal_stride_length")
        .or_else(|| {
            (!fields.iter().any(|f| f == "stride_length"))
                .then(|| head.iter().position(|h| h == "stride_length"))
                .flatten()
        });
    let num = |s: &str, name: &str, line: u64| -> Result<Option<f64>, PlotError> {
        if s.is_empty() {
            return Ok(None);
        }
        s.parse::<f64>().map(Some).map_err(|_| {
            table_err(
                path,
                format!("line {line}: `{name}` = `{s}` is not a number"),
            )
        })
    };
    let boolean = |s: &str, name: &str, line: u64| -> Result<bool, PlotError> {
        match s {
            "true" => Ok(true),
            "false" | "" => Ok(false),
            _ => Err(table_err(
                path,
                format!("line {line}: `{name}` = `{s}` is not true or false"),
            )),
        }
    };
    let mut points: BTreeMap<String, Point> = BTreeMap::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| table_err(path, e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let get = |j: usize| rec.get(j).unwrap_or("");
        let mut axis = Vec::with_capacity(axes.len());
        for (j, f) in axes.iter().zip(fields) {
            axis.push(
                num(get(*j), f, line)?
                    .ok_or_else(|| table_err(path, format!("line {line}: `{f}` is empty")))?,
            );
        }
        let id = get(pid).to_string();
        if id.is_empty() {
            return Err(table_err(path, format!("line {line}: `point_id` is empty")));
        }
        let row = StructureRow {
            structure: get(structure).to_string(),
            gait_class: Some(get(class).to_string()).filter(|s| !s.is_empty()),
            status: get(status).to_string(),
            cost: num(get(cost), "cost", line)?,
            metabolic_cost: num(get(metabolic), "metabolic_cost", line)?,
            cost_of_transport: num(get(cot), "cost_of_transport", line)?,
            optimal_stride_length: match stride {
                Some(j) => num(get(j), "optimal_stride_length", line)?,
                None => None,
            },
            warm: boolean(get(warm), "warm", line)?,
            winner: boolean(get(win), "winner", line)?,
            message: message
                .map(|j| get(j).to_string())
                .filter(|s| !s.is_empty()),
        };
        let p = points.entry(id.clone()).or_insert_with(|| Point {
            id,
            values: axis.clone(),
            ..Point::default()
        });
        if p.values != axis {
            return Err(table_err(
                path,
                format!(
                    "line {line}: point {} has axis values {axis:?} here but {:?} on an earlier line",
                    p.id, p.values
                ),
            ));
        }
        if let (true, Some(c), Some(v)) = (row.converged(), &row.gait_class, row.cost_of_transport)
        {
            let e = p.class_cot.entry(c.clone()).or_insert(v);
            *e = e.min(v);
        }
        if row.winner {
            p.winner_class = row.gait_class.clone();
            p.winner_cot = row.cost_of_transport;
            p.winner_stride = row.optimal_stride_length;
        }
        p.rows.push(row);
    }
    // a fixed-stride sweep has the column, but empty
    let has_stride = points.values().any(|p| p.winner_stride.is_some());
    Ok(Table { points, has_stride })
}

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

/// A slice of the grid for one phase diagram: the two plotted axes and the
/// fixed values of the others.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// (axis index, value) of every further varied axis.
    pub fixed: Vec<(usize, f64)>,
    /// File stem: `phase`, or `phase-FIELD=VALUE,…`.
    pub name: String,
    /// `FIELD = VALUE, …` (empty for a two-axis grid).
    pub title: String,
}

/// Most phase-diagram slices written for a grid of three or more varied axes.
pub const MAX_SLICES: usize = 16;

/// A sweep directory read for plotting: its manifest and table, with the
/// points indexed by their position on the grid.
#[derive(Debug, Clone)]
pub struct SweepTable {
    /// The manifest `sweep.json`.
    pub manifest: super::Manifest,
    /// The axis fields, in grid order.
    pub fields: Vec<String>,
    /// `points.csv`.
    pub table: Table,
    /// Indices of the axes with more than one value.
    pub varied: Vec<usize>,
    /// Point ids by their multi-index on the grid.
    by_index: HashMap<Vec<usize>, String>,
    /// Ids of rows whose axis values are not on the grid.
    pub off_grid: Vec<String>,
}

impl SweepTable {
    /// Read `dir/sweep.json` and `dir/points.csv`.
    pub fn load(dir: &Path) -> Result<SweepTable, PlotError> {
        let manifest = read_manifest(dir)?;
        let fields: Vec<String> = manifest.grid.axes.iter().map(|a| a.field.clone()).collect();
        let table = read_table(&dir.join("points.csv"), &fields)?;
        let varied: Vec<usize> = (0..fields.len())
            .filter(|&k| manifest.grid.axes[k].values.len() > 1)
            .collect();
        let mut by_index = HashMap::new();
        let mut off_grid = Vec::new();
        for p in table.points.values() {
            let idx: Option<Vec<usize>> = p
                .values
                .iter()
                .enumerate()
                .map(|(k, &v)| {
                    manifest
                        .grid
                        .axes
                        .get(k)?
                        .values
                        .iter()
                        .position(|&x| x == v)
                })
                .collect();
            match idx {
                Some(idx) => {
                    by_index.insert(idx, p.id.clone());
                }
                None => off_grid.push(p.id.clone()),
            }
        }
        Ok(SweepTable {
            manifest,
            fields,
            table,
            varied,
            by_index,
            off_grid,
        })
    }

    /// The point at a multi-index, if the table has it.
    pub fn at(&self, idx: &[usize]) -> Option<&Point> {
        self.by_index
            .get(idx)
            .and_then(|id| self.table.points.get(id))
    }

    /// The phase-diagram slices (two or more varied axes): one per
    /// combination of the values of the varied axes after the first two, at
    /// most [`MAX_SLICES`]; the note says what was cut.
    pub fn slices(&self) -> (Vec<Slice>, Option<String>) {
        if self.varied.len() < 2 {
            return (Vec::new(), None);
        }
        let axes = &self.manifest.grid.axes;
        let rest = &self.varied[2..];
        let mut fixed: Vec<Vec<(usize, f64)>> = vec![Vec::new()];
        for &k in rest {
            fixed = fixed
                .iter()
                .flat_map(|f| {
                    axes[k].values.iter().map(move |&v| {
                        let mut f = f.clone();
                        f.push((k, v));
                        f
                    })
                })
                .collect();
        }
        let mut note = None;
        if fixed.len() > MAX_SLICES {
            note = Some(format!(
                "{} phase-diagram slices over {}: only the first {MAX_SLICES} written",
                fixed.len(),
                rest.iter()
                    .map(|&k| self.fields[k].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            fixed.truncate(MAX_SLICES);
        }
        let slices = fixed
            .into_iter()
            .map(|fixed| {
                let (name, title) = if fixed.is_empty() {
                    ("phase".to_string(), String::new())
                } else {
                    let tag: Vec<String> = fixed
                        .iter()
                        .map(|(k, v)| format!("{}={v}", self.fields[*k]))
                        .collect();
                    let title: Vec<String> = fixed
                        .iter()
                        .map(|(k, v)| format!("{} = {v}", self.fields[*k]))
                        .collect();
                    (format!("phase-{}", tag.join(",")), title.join(", "))
                };
                Slice { fixed, name, title }
            })
            .collect();
        (slices, note)
    }

    /// The (x, y) axes of the phase diagrams: the first two varied axes.
    pub fn plane(&self) -> Option<(usize, usize)> {
        (self.varied.len() >= 2).then(|| (self.varied[0], self.varied[1]))
    }

    /// The cells of a slice, `cells[i * ny + j]` at x value i and y value j
    /// (None where the table has no row for that point).
    pub fn slice_grid(&self, slice: &Slice) -> Vec<Option<&Point>> {
        let Some((kx, ky)) = self.plane() else {
            return Vec::new();
        };
        let axes = &self.manifest.grid.axes;
        let (nx, ny) = (axes[kx].values.len(), axes[ky].values.len());
        let mut out = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            for j in 0..ny {
                let mut idx = vec![0usize; self.fields.len()];
                idx[kx] = i;
                idx[ky] = j;
                let mut ok = true;
                for (k, v) in &slice.fixed {
                    match axes[*k].values.iter().position(|x| x == v) {
                        Some(p) => idx[*k] = p,
                        None => ok = false,
                    }
                }
                out.push(if ok { self.at(&idx) } else { None });
            }
        }
        out
    }
}

/// What a phase diagram draws over its cells, computed once for the SVG
/// and the HTML map alike.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhaseLayers {
    /// Iso-cost-of-transport contours of the winners' COT: (level, segments),
    /// at round levels, levels without a segment left out.
    pub contours: Vec<(f64, Vec<Segment>)>,
    /// The interpolated walk–run boundary ([`walk_run_boundary`]).
    pub boundary: Vec<Segment>,
}

/// The iso-COT contours and the walk–run boundary over a slice's cells
/// (`grid[i * ys.len() + j]`, None where a point is missing).
pub fn phase_layers(xs: &[f64], ys: &[f64], grid: &[Option<&Point>]) -> PhaseLayers {
    let cot: Vec<f64> = grid
        .iter()
        .map(|p| p.and_then(|p| p.winner_cot).unwrap_or(f64::NAN))
        .collect();
    let (lo, hi) = cot
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let contours = contour_levels(lo, hi)
        .into_iter()
        .map(|level| (level, isolines(xs, ys, &cot, level)))
        .filter(|(_, s)| !s.is_empty())
        .collect();
    let walk: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| p.family_cot(&WALK_FAMILY)))
        .collect();
    let run: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| p.family_cot(&RUN_FAMILY)))
        .collect();
    let family: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| family_sign(p.winner_class.as_deref())))
        .collect();
    PhaseLayers {
        contours,
        boundary: walk_run_boundary(xs, ys, &walk, &run, &family),
    }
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
                stride_curve(&f, &fields[k], k, &pts)?;
                written.push(f);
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
    for i in 0..xs.len() {
        for j in 0..ny {
            let Some(p) = grid[i * ny + j] else { continue };
            let colour = match &p.winner_class {
                Some(c) => {
                    classes.insert(c.clone());
                    class_colour(c).mix(0.55).filled()
                }
                None => {
                    any_failed = true;
                    RGBColor(235, 235, 235).filled()
                }
            };
            cells.push(Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                colour,
            ));
        }
    }
    chart.draw_series(cells).map_err(&de)?;
    let layers = phase_layers(xs, ys, grid);
    let grey = RGBColor(60, 60, 60);
    for (level, segs) in &layers.contours {
        chart
            .draw_series(
                segs.iter()
                    .map(|s| PathElement::new(vec![s[0], s[1]], grey.stroke_width(1))),
            )
            .map_err(&de)?;
        let mid = segs[segs.len() / 2];
        let at = ((mid[0].0 + mid[1].0) / 2.0, (mid[0].1 + mid[1].1) / 2.0);
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{level}"),
                at,
                ("sans-serif", 11).into_font().color(&grey),
            )))
            .map_err(&de)?;
    }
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
        swatch(y, class_colour(c).mix(0.55).filled(), c)?;
        y += 26;
    }
    if any_failed {
        swatch(y, RGBColor(235, 235, 235).filled(), "no converged gait")?;
        y += 26;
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
        let col = class_colour(c);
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

/// The winner's (optimal) stride length against the single varied axis,
/// each point coloured by the winner's class.
fn stride_curve(path: &Path, field: &str, k: usize, pts: &[&Point]) -> Result<(), PlotError> {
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
    let (y0, y1) = range_of(q.iter().map(|p| p.1));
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
    let classes: BTreeSet<String> = q.iter().map(|p| p.2.clone()).collect();
    for c in classes {
        let col = class_colour(&c);
        chart
            .draw_series(
                q.iter()
                    .filter(|p| p.2 == c)
                    .map(|p| Circle::new((p.0, p.1), 4, col.filled())),
            )
            .map_err(&de)?
            .label(c.clone())
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, col.filled()));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    #[test]
    fn circle_contour_of_x2_plus_y2() {
        // f = x² + y² on [-1, 1]², level 0.501 (no grid point on it): the
        // circle r = √0.501. Linear interpolation of x² along an edge of
        // length h errs by at most h²/4, so every crossing has
        // |f − 0.501| ≤ h²/4.
        let n = 41;
        let (xs, ys) = (lin(-1.0, 1.0, n), lin(-1.0, 1.0, n));
        let h = 2.0 / (n - 1) as f64;
        let z: Vec<f64> = xs
            .iter()
            .flat_map(|x| ys.iter().map(move |y| x * x + y * y))
            .collect();
        let segs = isolines(&xs, &ys, &z, 0.501);
        assert!(!segs.is_empty());
        let mut sectors = [false; 36];
        let mut ends: HashMap<(u64, u64), usize> = HashMap::new();
        for s in &segs {
            for &(x, y) in s {
                assert!(
                    (x * x + y * y - 0.501).abs() <= h * h / 4.0 + 1e-12,
                    "({x}, {y})"
                );
                let a = y.atan2(x).to_degrees() + 180.0;
                sectors[((a / 10.0) as usize).min(35)] = true;
                *ends.entry((x.to_bits(), y.to_bits())).or_default() += 1;
            }
        }
        // the whole circle, and closed: every endpoint shared by two segments
        assert!(sectors.iter().all(|&s| s), "{sectors:?}");
        assert!(ends.values().all(|&c| c == 2), "open contour");
        // no contour below the minimum or above the maximum
        assert!(isolines(&xs, &ys, &z, -0.1).is_empty());
        assert!(isolines(&xs, &ys, &z, 2.5).is_empty());
    }

    #[test]
    fn linear_field_is_contoured_exactly_on_a_nonuniform_grid() {
        let xs = vec![0.1, 0.2, 0.5, 0.6, 1.3, 2.0];
        let ys = vec![0.3, 0.35, 0.9, 1.7];
        let f = |x: f64, y: f64| 2.0 * x - 3.0 * y;
        let z: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| f(x, y)))
            .collect();
        let segs = isolines(&xs, &ys, &z, -1.0);
        assert!(!segs.is_empty());
        for s in &segs {
            for &(x, y) in s {
                assert!((f(x, y) + 1.0).abs() < 1e-12);
            }
        }
        // a NaN corner removes its cells' segments, not the rest
        let mut z2 = z.clone();
        z2[2 * ys.len() + 1] = f64::NAN;
        let s2 = isolines(&xs, &ys, &z2, -1.0);
        assert!(s2.len() < segs.len() && !s2.is_empty());
    }

    #[test]
    fn saddle_cells_give_two_segments() {
        let xs = vec![0.0, 1.0];
        let ys = vec![0.0, 1.0];
        // corners (0,0)=1, (0,1)=0, (1,0)=0, (1,1)=1; level 0.4, centre 0.5 above
        let z = vec![1.0, 0.0, 0.0, 1.0];
        let s = isolines(&xs, &ys, &z, 0.4);
        assert_eq!(s.len(), 2);
        // the above corners (0,0) and (1,1) connect through the centre, so
        // each segment cuts off one below corner: (1,0) or (0,1)
        for seg in &s {
            let near_10 = seg.iter().all(|p| p.0 > 0.5 && p.1 < 0.5);
            let near_01 = seg.iter().all(|p| p.0 < 0.5 && p.1 > 0.5);
            assert!(near_10 || near_01, "{seg:?}");
        }
    }

    #[test]
    fn walk_run_boundary_lies_where_the_costs_cross() {
        // walk COT = 0.1 + 0.5 x, run COT = 0.3 + 0.2 x − 0.1 y: equal on the
        // line 0.3 x + 0.1 y = 0.2, i.e. x = (2 − y) / 3, inside the grid for
        // every y in [0, 1] (x from 0.667 down to 0.333)
        let xs = lin(0.0, 1.0, 7);
        let ys = lin(0.0, 1.0, 5);
        let walk: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |_| 0.1 + 0.5 * x))
            .collect();
        let run: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| 0.3 + 0.2 * x - 0.1 * y))
            .collect();
        // the winners' families agree with the costs (walk where cheaper)
        let family: Vec<f64> = walk
            .iter()
            .zip(&run)
            .map(|(w, r)| if w < r { -1.0 } else { 1.0 })
            .collect();
        let b = walk_run_boundary(&xs, &ys, &walk, &run, &family);
        // one segment per row of cells the line crosses, at least
        assert!(b.len() >= ys.len() - 1);
        let mut ymin = f64::INFINITY;
        let mut ymax = f64::NEG_INFINITY;
        for s in &b {
            for &(x, y) in s {
                assert!((0.3 * x + 0.1 * y - 0.2).abs() < 1e-12, "({x}, {y})");
                ymin = ymin.min(y);
                ymax = ymax.max(y);
            }
        }
        assert!(ymin.abs() < 1e-12 && (ymax - 1.0).abs() < 1e-12);
        // where a family has no converged gait, the boundary falls back to
        // the midpoints between walk-won and run-won cells: walks win at
        // x ≤ 0.5, runs at x ≥ 0.667, so it lies at x = 7/12
        let none = vec![f64::NAN; run.len()];
        let winners: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |_| if x < 0.6 { -1.0 } else { 1.0 }))
            .collect();
        let b = walk_run_boundary(&xs, &ys, &walk, &none, &winners);
        assert_eq!(b.len(), ys.len() - 1);
        for s in &b {
            for &(x, _) in s {
                assert!((x - 7.0 / 12.0).abs() < 1e-12, "{x}");
            }
        }
        // and with neither costs nor walk/run winners there is none
        let other = vec![f64::NAN; run.len()];
        assert!(walk_run_boundary(&xs, &ys, &walk, &none, &other).is_empty());
    }

    #[test]
    fn levels_are_round_and_inside() {
        let l = nice_levels(0.013, 0.27, 8);
        assert_eq!(l, vec![0.05, 0.1, 0.15, 0.2, 0.25]);
        let l = nice_levels(1.0, 9.0, 4);
        assert_eq!(l, vec![2.0, 4.0, 6.0, 8.0]);
        assert!(nice_levels(1.0, 1.0, 4).is_empty());
        assert!(nice_levels(f64::INFINITY, 1.0, 4).is_empty());
    }

    #[test]
    fn contour_levels_go_logarithmic_over_more_than_a_factor_20() {
        // within a factor 20: the evenly spaced round levels
        assert_eq!(contour_levels(0.02, 0.27), nice_levels(0.02, 0.27, 8));
        // 3e-5 to 0.2: 1-2-5 of every decade in between, exactly written
        let l = contour_levels(3e-5, 0.2);
        assert_eq!(
            l,
            vec![5e-5, 1e-4, 2e-4, 5e-4, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1]
        );
        assert!(l.iter().all(|&v| v > 3e-5 && v < 0.2));
        // a zero or negative lower end has no decades: even levels
        assert_eq!(contour_levels(0.0, 1.0), nice_levels(0.0, 1.0, 8));
    }

    #[test]
    fn labels_state_the_units_where_they_apply() {
        assert_eq!(
            axis_label("speed"),
            "speed (non-dimensional: leg length, mass, g = 1)"
        );
        assert_eq!(axis_label("intervals"), "intervals");
    }
}
