//! `gaitopt sweep merge OUT DIR…`: the shard directories of one sweep into
//! one, checking that their manifests agree (and were written by the same
//! gaitopt version) and reporting missing and duplicate points. Journal
//! lines that are not records of the sweep are left out and reported with
//! their line numbers. OUT must be empty or new, unless `force`: a merge
//! into an existing sweep would mix its gaits with the merged ones.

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
    /// Journal lines left out, each with its file and line number.
    pub warnings: Vec<String>,
}

/// What `merge` may replace in OUT with `force`: the files a sweep writes.
const SWEEP_FILES: [&str; 6] = [
    MANIFEST,
    JOURNAL,
    journal::QUARANTINE,
    "points.csv",
    "points.parquet",
    super::WARM_DIR,
];

/// Refuse an OUT that is one of the inputs, or (without `force`) that holds
/// anything; with `force`, remove the sweep files it holds.
fn prepare_out(out: &Path, dirs: &[PathBuf], force: bool) -> Result<(), SweepError> {
    let same = |d: &Path| match (out.canonicalize(), d.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(d) = dirs.iter().find(|d| same(d)) {
        return Err(SweepError::Manifest(format!(
            "OUT {} is also an input ({}): merge into a new directory",
            out.display(),
            d.display()
        )));
    }
    let entries = match std::fs::read_dir(out) {
        Ok(e) => e.count(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => {
            return Err(SweepError::Io(
                anyhow::Error::from(e).context(format!("reading {}", out.display())),
            ))
        }
    };
    if entries == 0 {
        return Ok(());
    }
    if !force {
        return Err(SweepError::Manifest(format!(
            "OUT {} is not empty ({entries} entries): merge into a new or empty directory, or pass --force to replace the sweep there",
            out.display()
        )));
    }
    for name in SWEEP_FILES.iter().copied().chain(["gaits"]) {
        let p = out.join(name);
        let removed = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        match removed {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(SweepError::Io(
                    anyhow::Error::from(e).context(format!("removing {}", p.display())),
                ))
            }
            _ => {}
        }
    }
    Ok(())
}

/// Merge `dirs` into `out` (journal, tables, gaits, manifest). `out` must
/// be new or empty unless `force`, which replaces the sweep there; the
/// shards must be of one sweep and one gaitopt version unless `force`.
pub fn merge(out: &Path, dirs: &[PathBuf], force: bool) -> Result<MergeReport, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Grid {
            field: "DIR".into(),
            message: "no sweep directory to merge".into(),
        });
    }
    let first = read_manifest(&dirs[0])?;
    let mut by_id: HashMap<String, (Record, usize)> = HashMap::new();
    let mut duplicates = Vec::new();
    let mut warnings = Vec::new();
    let mut journals = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?;
        if let Some(why) = first.same_sweep(&m) {
            return Err(SweepError::Manifest(format!(
                "{} and {} are not shards of one sweep: {why}",
                dirs[0].display(),
                d.display()
            )));
        }
        if m.gaitopt_version != first.gaitopt_version && !force {
            return Err(SweepError::Manifest(format!(
                "{} was written by gaitopt {} and {} by gaitopt {}: their results need not agree; pass --force to merge them anyway",
                dirs[0].display(),
                first.gaitopt_version,
                d.display(),
                m.gaitopt_version
            )));
        }
        let jpath = d.join(JOURNAL);
        let checked = journal::read_checked(&jpath, &first.grid)?;
        for b in &checked.bad {
            warnings.push(format!(
                "{} line {}: {}; left out",
                jpath.display(),
                b.line,
                b.reason
            ));
        }
        journals.push(checked.records);
    }
    prepare_out(out, dirs, force)?;
    for (k, records) in journals.into_iter().enumerate() {
        for r in records {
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
        warnings,
    })
}
