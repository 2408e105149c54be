//! The crash-safe journal: one JSON line per finished point, appended with a
//! single `write` and fsync'd before the point counts as done. A torn last
//! line (a kill mid-write) is ignored on reading and cut off before a resume
//! appends, so finished points are never lost, corrupted or duplicated.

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
/// directory, fsync'd, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = File::create(&tmp).with_context(|| format!("writing {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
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
