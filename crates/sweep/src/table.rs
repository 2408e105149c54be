//! The tables, rebuilt from journal records: `points.csv` and
//! `points.parquet`, one row per (point, structure), sorted by point id.

use super::journal::{write_atomic, Record};
#[cfg(feature = "parquet")]
use anyhow::Context;
use anyhow::Result;
#[cfg(feature = "parquet")]
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
#[cfg(feature = "parquet")]
use arrow_schema::{DataType, Field, Schema};
#[cfg(feature = "parquet")]
use parquet::arrow::ArrowWriter;
use std::path::Path;
#[cfg(feature = "parquet")]
use std::sync::Arc;

/// Columns after the point id and the varied fields.
pub const COLUMNS: [&str; 23] = [
    "structure",
    "gait_class",
    "status",
    "cost",
    "metabolic_cost",
    "positive_work",
    "negative_work",
    "cost_of_transport",
    "swing_cost",
    "optimal_stride_length",
    "double_support_fraction",
    "flight_fraction",
    "peak_leg_force",
    "symmetric",
    "iterations",
    "time_s",
    "warm",
    "winner",
    "cost_formulation",
    "cost_smoothing",
    "tied_with",
    "resolved",
    "message",
];

/// One cell.
enum Cell {
    Str(Option<String>),
    F(Option<f64>),
    U(Option<u64>),
    B(Option<bool>),
}

fn cells(rec: &Record, r: &super::point::Row) -> Vec<Cell> {
    let mut c = vec![Cell::Str(Some(rec.id.clone()))];
    c.extend(rec.values.iter().map(|v| Cell::F(Some(*v))));
    c.extend([
        Cell::Str(Some(r.structure.clone())),
        Cell::Str(r.gait_class.clone()),
        Cell::Str(Some(r.status.clone())),
        Cell::F(r.cost),
        Cell::F(r.metabolic_cost),
        Cell::F(r.positive_work),
        Cell::F(r.negative_work),
        Cell::F(r.cost_of_transport),
        Cell::F(r.swing_cost),
        Cell::F(r.optimal_stride_length),
        Cell::F(r.double_support_fraction),
        Cell::F(r.flight_fraction),
        Cell::F(r.peak_leg_force),
        Cell::B(r.symmetric),
        Cell::U(r.iterations),
        Cell::F(Some(r.time_s)),
        Cell::B(Some(r.warm)),
        Cell::B(Some(r.winner)),
        Cell::Str(r.cost_formulation.clone()),
        Cell::F(r.cost_smoothing),
        Cell::Str(r.tied_with.clone()),
        Cell::B(r.resolved),
        Cell::Str(r.message.clone()),
    ]);
    c
}

/// Column names: `point_id`, the varied fields, then [`COLUMNS`].
pub fn header(fields: &[String]) -> Vec<String> {
    let mut h = vec!["point_id".to_string()];
    h.extend(fields.iter().cloned());
    h.extend(COLUMNS.iter().map(|s| s.to_string()));
    h
}

fn sorted(records: &[Record]) -> Vec<&Record> {
    let mut v: Vec<&Record> = records.iter().collect();
    v.sort_by_key(|r| r.linear);
    v
}

/// The rows of the tables: one per (point, structure), sorted by point.
fn rows_of(records: &[Record]) -> Vec<Vec<Cell>> {
    let mut rows = Vec::new();
    for rec in sorted(records) {
        for r in &rec.rows {
            rows.push(cells(rec, r));
        }
    }
    rows
}

/// The cells of an empty row: the kind of each column (fixed per column).
fn probe(fields: &[String]) -> Vec<Cell> {
    cells(
        &Record {
            id: String::new(),
            linear: 0,
            position: 0,
            index: Vec::new(),
            values: vec![0.0; fields.len()],
            rows: Vec::new(),
        },
        &super::point::Row::default(),
    )
}

/// One column of the tables, typed as in `points.parquet`; `None` is a
/// missing value (an empty cell of `points.csv`).
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Text (`point_id`, `structure`, `gait_class`, `status`, `message`).
    Str(Vec<Option<String>>),
    /// A float (the varied fields and the figures).
    F64(Vec<Option<f64>>),
    /// A count (`iterations`).
    U64(Vec<Option<u64>>),
    /// A flag (`symmetric`, `warm`, `winner`).
    Bool(Vec<Option<bool>>),
}

/// The tables in memory: each column of [`header`] with its cells, rows in
/// the order of `points.csv` (for front ends that hand the table over
/// without reading a file, e.g. the Python module's DataFrame).
pub fn columns(fields: &[String], records: &[Record]) -> Vec<(String, Column)> {
    let rows = rows_of(records);
    header(fields)
        .into_iter()
        .zip(probe(fields))
        .enumerate()
        .map(|(j, (name, kind))| {
            let col = match kind {
                Cell::Str(_) => Column::Str(
                    rows.iter()
                        .map(|r| match &r[j] {
                            Cell::Str(s) => s.clone(),
                            _ => None,
                        })
                        .collect(),
                ),
                Cell::F(_) => Column::F64(
                    rows.iter()
                        .map(|r| match &r[j] {
                            Cell::F(f) => *f,
                            _ => None,
                        })
                        .collect(),
                ),
                Cell::U(_) => Column::U64(
                    rows.iter()
                        .map(|r| match &r[j] {
                            Cell::U(u) => *u,
                            _ => None,
                        })
                        .collect(),
                ),
                Cell::B(_) => Column::Bool(
                    rows.iter()
                        .map(|r| match &r[j] {
                            Cell::B(b) => *b,
                            _ => None,
                        })
                        .collect(),
                ),
            };
            (name, col)
        })
        .collect()
}

/// Write `points.csv` (floats in shortest round-trip form; an empty cell is
/// a missing value) and, with the `parquet` feature, `points.parquet` into
/// `dir`.
pub fn write_tables(dir: &Path, fields: &[String], records: &[Record]) -> Result<()> {
    let rows = rows_of(records);
    let head = header(fields);

    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&head)?;
    for row in &rows {
        w.write_record(row.iter().map(|c| match c {
            Cell::Str(s) => s.clone().unwrap_or_default(),
            Cell::F(f) => f.map(|x| format!("{x:?}")).unwrap_or_default(),
            Cell::U(u) => u.map(|x| x.to_string()).unwrap_or_default(),
            Cell::B(b) => b.map(|x| x.to_string()).unwrap_or_default(),
        }))?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    write_atomic(&dir.join("points.csv"), &bytes)?;

    #[cfg(feature = "parquet")]
    write_parquet(dir, fields, &head, &rows)?;
    Ok(())
}

/// `points.parquet`: one column per header entry, typed by the first row's
/// cells (the cell kinds are fixed per column).
#[cfg(feature = "parquet")]
fn write_parquet(dir: &Path, fields: &[String], head: &[String], rows: &[Vec<Cell>]) -> Result<()> {
    let kinds: Vec<DataType> = probe(fields)
        .iter()
        .map(|c| match c {
            Cell::Str(_) => DataType::Utf8,
            Cell::F(_) => DataType::Float64,
            Cell::U(_) => DataType::UInt64,
            Cell::B(_) => DataType::Boolean,
        })
        .collect();
    let schema = Arc::new(Schema::new(
        head.iter()
            .zip(&kinds)
            .map(|(n, k)| Field::new(n, k.clone(), true))
            .collect::<Vec<_>>(),
    ));
    let cols: Vec<ArrayRef> = (0..head.len())
        .map(|j| -> ArrayRef {
            match kinds[j] {
                DataType::Utf8 => {
                    Arc::new(StringArray::from_iter(rows.iter().map(|r| match &r[j] {
                        Cell::Str(s) => s.clone(),
                        _ => None,
                    })))
                }
                DataType::Float64 => {
                    Arc::new(Float64Array::from_iter(rows.iter().map(|r| match &r[j] {
                        Cell::F(f) => *f,
                        _ => None,
                    })))
                }
                DataType::UInt64 => {
                    Arc::new(UInt64Array::from_iter(rows.iter().map(|r| match &r[j] {
                        Cell::U(u) => *u,
                        _ => None,
                    })))
                }
                _ => Arc::new(BooleanArray::from_iter(rows.iter().map(|r| match &r[j] {
                    Cell::B(b) => *b,
                    _ => None,
                }))),
            }
        })
        .collect();
    let batch = RecordBatch::try_new(schema.clone(), cols).context("building the Arrow batch")?;
    let mut buf = Vec::new();
    {
        let mut pw = ArrowWriter::try_new(&mut buf, schema, None).context("parquet writer")?;
        pw.write(&batch).context("writing parquet")?;
        pw.close().context("closing parquet")?;
    }
    write_atomic(&dir.join("points.parquet"), &buf)?;
    Ok(())
}
