//! A sweep directory read back for plotting: `points.csv` by column name
//! into points with their structures' rows, and `sweep.json`'s grid to
//! place each point on it and cut phase-diagram slices.

use super::PlotError;
use crate::read_manifest;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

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
    /// The cost per stride as minimised (m g l), in `cost_formulation`.
    pub cost: Option<f64>,
    /// `exact` or `smoothed` (none in a table written before the column).
    pub cost_formulation: Option<String>,
    /// ε of a smoothed cost, 0 when exact.
    pub cost_smoothing: Option<f64>,
    /// On the winner's row, the tied structures of other classes.
    pub tied_with: Option<String>,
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

    /// The first gait class the winner ties with (its row's `tied_with`
    /// lists `structure (class)` entries), if it ties.
    pub fn tied_class(&self) -> Option<&str> {
        let w = self.rows.iter().find(|r| r.winner)?;
        let t = w.tied_with.as_deref()?;
        let open = t.find('(')?;
        let close = open + t[open..].find(')')?;
        Some(&t[open + 1..close])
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
    // optional columns: a table written before them still reads
    let optional = |name: &str| head.iter().position(|h| h == name);
    let message = optional("message");
    let (formulation, smoothing, tied) = (
        optional("cost_formulation"),
        optional("cost_smoothing"),
        optional("tied_with"),
    );
    let text = |j: Option<usize>, rec: &csv::StringRecord| {
        j.and_then(|j| rec.get(j))
            .filter(|s| !s.is_empty())
            .map(str::to_string)
    };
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
            cost_formulation: text(formulation, &rec),
            cost_smoothing: match smoothing {
                Some(j) => num(get(j), "cost_smoothing", line)?,
                None => None,
            },
            tied_with: text(tied, &rec),
            metabolic_cost: num(get(metabolic), "metabolic_cost", line)?,
            cost_of_transport: num(get(cot), "cost_of_transport", line)?,
            optimal_stride_length: match stride {
                Some(j) => num(get(j), "optimal_stride_length", line)?,
                None => None,
            },
            warm: boolean(get(warm), "warm", line)?,
            winner: boolean(get(win), "winner", line)?,
            message: text(message, &rec),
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
    pub manifest: crate::Manifest,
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
