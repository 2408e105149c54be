//! `gaitopt sweep merge OUT DIR…`: the shard directories of one sweep into
//! one, checking that their manifests agree and reporting missing and
//! duplicate points.

use super::journal::{self, point_id, Record, JOURNAL};
use super::{fields, gait_path, read_manifest, table, SweepError, MANIFEST};
use anyhow::Context;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What a merge found.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// Points in the grid.
    pub points: usize,
    /// Points present in the merged table.
    pub present: usize,
    /// Ids of grid points no directory has.
    pub missing: Vec<String>,
    /// Ids found in more than one directory (the first is kept).
    pub duplicates: Vec<String>,
}

/// Merge `dirs` into `out` (journal, tables, gaits, manifest).
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<MergeReport, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Grid {
            field: "DIR".into(),
            message: "no sweep directory to merge".into(),
        });
    }
    let first = read_manifest(&dirs[0])?;
    let mut by_id: HashMap<String, (Record, usize)> = HashMap::new();
    let mut duplicates = Vec::new();
    for (k, d) in dirs.iter().enumerate() {
        let m = read_manifest(d)?;
        if let Some(why) = first.same_sweep(&m) {
            return Err(SweepError::Manifest(format!(
                "{} and {} are not shards of one sweep: {why}",
                dirs[0].display(),
                d.display()
            )));
        }
        for r in journal::read(&d.join(JOURNAL))? {
            if by_id.contains_key(&r.id) {
                duplicates.push(r.id.clone());
            } else {
                by_id.insert(r.id.clone(), (r, k));
            }
        }
    }
    let missing: Vec<String> = (0..first.points)
        .map(point_id)
        .filter(|id| !by_id.contains_key(id))
        .collect();
    std::fs::create_dir_all(out.join("gaits"))
        .with_context(|| format!("creating {}", out.display()))?;
    let mut recs: Vec<(Record, usize)> = by_id.into_values().collect();
    recs.sort_by_key(|(r, _)| r.linear);
    let mut lines = Vec::new();
    for (r, k) in &recs {
        let src = gait_path(&dirs[*k], &r.id);
        if src.exists() {
            let bytes =
                std::fs::read(&src).with_context(|| format!("reading {}", src.display()))?;
            journal::write_atomic(&gait_path(out, &r.id), &bytes)?;
        }
        lines.extend(serde_json::to_vec(r).map_err(anyhow::Error::from)?);
        lines.push(b'\n');
    }
    journal::write_atomic(&out.join(JOURNAL), &lines)?;
    let mut man = first.clone();
    man.shard = None;
    man.positions = [0, first.points];
    man.merged_from = dirs.iter().map(|d| d.display().to_string()).collect();
    journal::write_atomic(
        &out.join(MANIFEST),
        &serde_json::to_vec_pretty(&man).map_err(anyhow::Error::from)?,
    )?;
    let records: Vec<Record> = recs.into_iter().map(|(r, _)| r).collect();
    table::write_tables(out, &fields(&first.grid), &records)?;
    Ok(MergeReport {
        points: first.points,
        present: records.len(),
        missing,
        duplicates,
    })
}
