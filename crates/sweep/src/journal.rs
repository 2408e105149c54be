//! The crash-safe journal: one JSON line per finished point, appended with a
//! single `write` and fsync'd before the point counts as done. A torn last
//! line (a kill mid-write) is ignored on reading and cut off before a resume
//! appends, so finished points are never lost, corrupted or duplicated.
//!
//! A journal is also input: it may have been edited, copied between sweeps
//! or damaged. [`parse_checked`] checks every complete line against the
//! manifest (the id, the grid index, the values, the traversal position) and
//! returns the lines that fail with their line numbers; [`quarantine`] moves
//! them out of the journal into [`QUARANTINE`], so a resume, a merge or a
//! library never takes a point that is not of its grid.

use super::grid::Grid;
use super::point::Row;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;
use std::sync::Mutex;

/// File name of the journal inside a sweep directory.
pub const JOURNAL: &str = "journal.jsonl";

/// Where [`quarantine`] moves the journal lines that are not records of the
/// sweep: one JSON object a line, `{"line": N, "reason": …, "text": …}`.
pub const QUARANTINE: &str = "journal.quarantine.jsonl";

/// One finished point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Point id, `p` + the row-major index (stable across shards).
    pub id: String,
    /// Row-major index in the grid.
    pub linear: usize,
    /// Position in the snake traversal order.
    pub position: usize,
    /// Index along each axis.
    pub index: Vec<usize>,
    /// The value of each axis field.
    pub values: Vec<f64>,
    /// One row per structure.
    pub rows: Vec<Row>,
}

/// The id of the point with row-major index `linear`.
pub fn point_id(linear: usize) -> String {
    format!("p{linear:06}")
}

/// Records of a journal file, in file order, first occurrence of each id
/// kept; lines that do not parse (a torn last line) are skipped. A missing
/// file has no records.
pub fn read(path: &Path) -> Result<Vec<Record>> {
    let mut text = String::new();
    match File::open(path) {
        Ok(mut f) => {
            f.read_to_string(&mut text)
                .with_context(|| format!("reading {}", path.display()))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("opening {}", path.display())),
    }
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    // only newline-terminated lines are complete records
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    for line in complete.lines() {
        if let Ok(r) = serde_json::from_str::<Record>(line) {
            if seen.insert(r.id.clone()) {
                out.push(r);
            }
        }
    }
    Ok(out)
}

/// Whether `id` has the form of a point id: `p` and six or more digits.
pub fn is_point_id(id: &str) -> bool {
    id.strip_prefix('p')
        .is_some_and(|d| d.len() >= 6 && d.bytes().all(|b| b.is_ascii_digit()))
}

/// A complete journal line that is not a record of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BadLine {
    /// Its line number, from 1.
    pub line: usize,
    /// Why it is refused.
    pub reason: String,
    /// The line as it was.
    pub text: String,
}

/// The records of a journal that fit the manifest, and the lines that do not.
#[derive(Debug, Clone, Default)]
pub struct Checked {
    /// The records, first occurrence of each id, in file order.
    pub records: Vec<Record>,
    /// The refused lines.
    pub bad: Vec<BadLine>,
}

/// Why `r` is not a record of a sweep over `grid` whose snake traversal is
/// `order`, or `None`.
pub fn record_defect(r: &Record, grid: &Grid, order: &[Vec<usize>]) -> Option<String> {
    if !is_point_id(&r.id) {
        return Some(format!("id {:?} is not a point id (p and 6 digits)", r.id));
    }
    let shape = grid.shape();
    if r.index.len() != shape.len() || r.index.iter().zip(&shape).any(|(i, n)| i >= n) {
        return Some(format!(
            "index {:?} is not in the grid's shape {shape:?}",
            r.index
        ));
    }
    let linear = grid.linear(&r.index);
    if r.linear != linear || r.id != point_id(linear) {
        return Some(format!(
            "id {} and linear index {} do not match the grid index {:?} (point {})",
            r.id,
            r.linear,
            r.index,
            point_id(linear)
        ));
    }
    let want = grid.values(&r.index);
    if r.values.len() != want.len()
        || r.values
            .iter()
            .zip(&want)
            .any(|(a, b)| a.to_bits() != b.to_bits())
    {
        return Some(format!(
            "values {:?} are not the grid's {want:?} at index {:?}",
            r.values, r.index
        ));
    }
    if order.get(r.position) != Some(&r.index) {
        return Some(format!(
            "position {} is not the traversal position of index {:?}",
            r.position, r.index
        ));
    }
    if r.rows.iter().filter(|row| row.winner).count() > 1 {
        return Some("more than one winning row".into());
    }
    None
}

/// The records of journal text `text` checked against `grid` (see
/// [`record_defect`]); only newline-terminated lines count (a torn last line
/// is neither a record nor a bad line), and a repeated id keeps its first
/// record.
pub fn parse_checked(text: &str, grid: &Grid) -> Checked {
    let order = super::order::snake(&grid.shape());
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut seen = HashSet::new();
    let mut out = Checked::default();
    for (k, line) in complete.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |reason: String| BadLine {
            line: k + 1,
            reason,
            text: line.to_string(),
        };
        match serde_json::from_str::<Record>(line) {
            Err(e) => out.bad.push(bad(format!("not a journal record: {e}"))),
            Ok(r) => match record_defect(&r, grid, &order) {
                Some(why) => out.bad.push(bad(why)),
                None => {
                    if seen.insert(r.id.clone()) {
                        out.records.push(r);
                    }
                }
            },
        }
    }
    out
}

/// [`parse_checked`] of the journal file `path` (a missing file has no
/// records).
pub fn read_checked(path: &Path, grid: &Grid) -> Result<Checked> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(parse_checked(&text, grid)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Checked::default()),
        Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
    }
}

/// Move `bad` (lines of the journal in `dir`) out of it: appended to
/// [`QUARANTINE`], and the journal rewritten atomically without them. The
/// warnings to show, one per line, each with its line number.
pub fn quarantine(dir: &Path, bad: &[BadLine]) -> Result<Vec<String>> {
    if bad.is_empty() {
        return Ok(Vec::new());
    }
    let jpath = dir.join(JOURNAL);
    let qpath = dir.join(QUARANTINE);
    let mut q = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&qpath)
        .with_context(|| format!("opening {}", qpath.display()))?;
    let mut text = String::new();
    for b in bad {
        text.push_str(&serde_json::to_string(b)?);
        text.push('\n');
    }
    q.write_all(text.as_bytes())
        .and_then(|()| q.sync_data())
        .with_context(|| format!("writing {}", qpath.display()))?;
    let old =
        std::fs::read_to_string(&jpath).with_context(|| format!("reading {}", jpath.display()))?;
    let drop: HashSet<usize> = bad.iter().map(|b| b.line).collect();
    let mut kept = String::with_capacity(old.len());
    for (k, line) in old.split_inclusive('\n').enumerate() {
        if !drop.contains(&(k + 1)) {
            kept.push_str(line);
        }
    }
    write_atomic(&jpath, kept.as_bytes())?;
    Ok(bad
        .iter()
        .map(|b| {
            format!(
                "{} line {}: {}; moved to {}",
                jpath.display(),
                b.line,
                b.reason,
                qpath.display()
            )
        })
        .collect())
}

/// An open journal for appending.
pub struct Journal {
    file: Mutex<File>,
}

impl Journal {
    /// Open (creating) the journal, first cutting off an incomplete last
    /// line so the next record starts on a line of its own.
    pub fn open(path: &Path) -> Result<Journal> {
        if let Ok(bytes) = std::fs::read(path) {
            let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            if keep < bytes.len() {
                let f = OpenOptions::new()
                    .write(true)
                    .open(path)
                    .with_context(|| format!("opening {}", path.display()))?;
                f.set_len(keep as u64)
                    .with_context(|| format!("truncating {}", path.display()))?;
                f.sync_all()?;
            }
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Journal {
            file: Mutex::new(file),
        })
    }

    /// Append one record as a single write, then fsync.
    pub fn append(&self, r: &Record) -> Result<()> {
        let mut line = serde_json::to_string(r)?;
        line.push('\n');
        let mut f = self
            .file
            .lock()
            .map_err(|_| anyhow::anyhow!("journal lock poisoned"))?;
        f.write_all(line.as_bytes())
            .context("writing the journal")?;
        f.sync_data().context("syncing the journal")?;
        Ok(())
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same
/// directory, fsync'd, then renamed over `path`. On any error the temporary
/// file is removed, and the error names `path` (and the temporary file).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let written = File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        })
        .and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e)
            .with_context(|| format!("writing {} (through {})", path.display(), tmp.display()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torn_last_line_is_ignored_and_cut_before_appending() {
        let dir = std::env::temp_dir().join(format!("gaitopt-journal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(JOURNAL);
        let _ = std::fs::remove_file(&p);
        let rec = |i: usize| Record {
            id: point_id(i),
            linear: i,
            position: i,
            index: vec![i],
            values: vec![i as f64],
            rows: Vec::new(),
        };
        let j = Journal::open(&p).unwrap();
        j.append(&rec(0)).unwrap();
        j.append(&rec(0)).unwrap();
        drop(j);
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(br#"{"id":"p000001","lin"#).unwrap();
        drop(f);
        assert_eq!(read(&p).unwrap(), vec![rec(0)]);
        let j = Journal::open(&p).unwrap();
        j.append(&rec(1)).unwrap();
        assert_eq!(read(&p).unwrap(), vec![rec(0), rec(1)]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
