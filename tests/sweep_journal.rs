//! A sweep directory is input too: `--resume` checks the journal against
//! the manifest and quarantines what does not fit, naming line numbers; a
//! missing gait file is noticed; `sweep merge` refuses to overwrite a sweep;
//! a complete run leaves no seed or temporary file behind.

use gaitopt_sweep::journal::{self, QUARANTINE};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gaitopt(args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gaitopt"));
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
        "GAITOPT_SHARD_COUNT",
    ] {
        c.env_remove(v);
    }
    c.args(args).output().expect("run gaitopt")
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "gaitopt-sweep-journal-{tag}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 4-point speed sweep, fast (24 intervals, one start, one structure).
fn sweep(out: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        "sweep",
        "--grid",
        "speed=[0.3,0.34,0.38,0.42]",
        "--stride",
        "1.2",
        "--intervals",
        "24",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(extra);
    gaitopt(&a)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn lines(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn damaged_journal_lines_are_quarantined_with_their_line_numbers_on_resume() {
    let root = temp("resume");
    let dir = root.join("s");
    let o = sweep(&dir, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let jpath = dir.join(journal::JOURNAL);
    let mut l = lines(&jpath);
    assert_eq!(l.len(), 4);
    // line 2: not JSON; line 3: `values: []` (which broke every resume);
    // line 4: an id out of the grid with `../`
    l[1] = "{ not a record".into();
    let mut r: serde_json::Value = serde_json::from_str(&l[2]).unwrap();
    r["values"] = serde_json::json!([]);
    l[2] = r.to_string();
    let mut r: serde_json::Value = serde_json::from_str(&l[3]).unwrap();
    r["id"] = serde_json::json!("../../x");
    l[3] = r.to_string();
    std::fs::write(&jpath, l.join("\n") + "\n").unwrap();
    let o = sweep(&dir, &["--resume"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    for n in [2, 3, 4] {
        assert!(
            err.contains(&format!("line {n}:")),
            "line {n} not reported: {err}"
        );
    }
    assert!(!err.contains("line 1:"), "{err}");
    // moved out, the points solved again, the journal whole
    assert_eq!(lines(&dir.join(QUARANTINE)).len(), 3);
    let recs = journal::read(&jpath).unwrap();
    assert_eq!(recs.len(), 4);
    assert!(recs.iter().all(|r| journal::is_point_id(&r.id)));
    let csv = std::fs::read_to_string(dir.join("points.csv")).unwrap();
    assert!(!csv.contains("../"), "{csv}");
    // a complete run leaves no seed and no temporary file
    assert!(!dir.join("warm").exists());
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp"), "left behind: {n}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_missing_gait_file_is_noticed_on_resume_and_solved_again() {
    let root = temp("missing");
    let dir = root.join("s");
    assert_eq!(sweep(&dir, &[]).status.code(), Some(0));
    std::fs::remove_file(dir.join("gaits/p000001.json")).unwrap();
    let o = sweep(&dir, &["--resume"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("p000001") && err.contains("missing"), "{err}");
    assert!(dir.join("gaits/p000001.json").is_file());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn merge_into_a_full_directory_is_refused_without_force() {
    let root = temp("merge");
    let (a, b) = (root.join("a"), root.join("b"));
    assert_eq!(sweep(&a, &[]).status.code(), Some(0));
    assert_eq!(sweep(&b, &[]).status.code(), Some(0));
    let before = lines(&b.join(journal::JOURNAL));
    let o = gaitopt(&["sweep", "merge", b.to_str().unwrap(), a.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("not empty") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(lines(&b.join(journal::JOURNAL)), before, "OUT was touched");
    // OUT as one of the inputs: refused even with --force
    let o = gaitopt(&[
        "sweep",
        "merge",
        "--force",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // with --force the old sweep is replaced, not mixed in
    std::fs::write(b.join("gaits/p999999.json"), "{}").unwrap();
    let o = gaitopt(&[
        "sweep",
        "merge",
        "--force",
        b.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!b.join("gaits/p999999.json").exists());
    assert_eq!(std::fs::read_dir(b.join("gaits")).unwrap().count(), 4);
    // a shard of another gaitopt version is refused without --force
    let man = a.join("sweep.json");
    let text = std::fs::read_to_string(&man).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["gaitopt_version"] = serde_json::json!("0.0.1");
    std::fs::write(&man, m.to_string()).unwrap();
    let c = root.join("c");
    let o = gaitopt(&[
        "sweep",
        "merge",
        c.to_str().unwrap(),
        b.to_str().unwrap(),
        a.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("0.0.1"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}
