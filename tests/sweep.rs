//! `gaitopt sweep`: bad input exits 2 naming the field; a small (V, D) map
//! has the physically expected gait classes; a SIGKILLed sweep resumes to
//! the same table as an uninterrupted one; shards merge to the same table.

mod common;

use gaitopt_sweep::journal::{self, Record};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_gaitopt")
}

fn gaitopt(args: &[&str]) -> std::process::Output {
    Command::new(exe())
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .expect("run gaitopt")
}

/// The 3 × 2 (V, D) telescoping work-cost map of these tests.
const GRID: [&str; 10] = [
    "sweep",
    "--grid",
    "speed=[0.3,1.0,2.0]",
    "--grid",
    "stride_length=[0.8,1.6]",
    "--intervals",
    "20",
    "--starts",
    "1",
    "--quiet",
];

fn sweep_into(dir: &Path, extra: &[&str]) -> std::process::Output {
    let mut a: Vec<&str> = GRID.to_vec();
    let d = dir.to_str().unwrap();
    a.extend(["--out", d]);
    a.extend(extra);
    gaitopt(&a)
}

fn records(dir: &Path) -> Vec<Record> {
    let mut r = journal::read(&dir.join(journal::JOURNAL)).unwrap();
    r.sort_by_key(|r| r.linear);
    r
}

/// Same points, same rows: structures, statuses, classes, winners; costs
/// within 1e-9 relative.
fn assert_same(a: &[Record], b: &[Record]) {
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        assert_eq!((&p.id, &p.values), (&q.id, &q.values));
        assert_eq!(p.rows.len(), q.rows.len(), "{}", p.id);
        for (x, y) in p.rows.iter().zip(&q.rows) {
            assert_eq!(
                (&x.structure, &x.status, &x.gait_class, x.winner),
                (&y.structure, &y.status, &y.gait_class, y.winner),
                "{}",
                p.id
            );
            match (x.cost, y.cost) {
                (Some(c), Some(d)) => {
                    assert!(
                        (c - d).abs() <= 1e-9 * c.abs().max(d.abs()),
                        "{}: {c} vs {d}",
                        p.id
                    )
                }
                (None, None) => {}
                other => panic!("{}: {other:?}", p.id),
            }
        }
    }
}

fn winner_class(r: &Record) -> String {
    r.rows
        .iter()
        .find(|w| w.winner)
        .and_then(|w| w.gait_class.clone())
        .unwrap_or_default()
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let d = common::scratch("sweep-bad");
    let out = d.to_str().unwrap();
    for (args, word) in [
        (vec!["sweep", "--out", out], "grid"),
        (vec!["sweep", "--out", out, "--grid", "speed=[]"], "speed"),
        (
            vec!["sweep", "--out", out, "--grid", "speed=1:2:0"],
            "speed",
        ),
        (
            vec!["sweep", "--out", out, "--grid", "sped=0.2:1:3"],
            "sped",
        ),
        (vec!["sweep", "--out", out, "--grid", "cost=1:2:2"], "cost"),
        (
            vec!["sweep", "--out", out, "--grid", "symmetric=[0,1]"],
            "symmetric",
        ),
        (
            vec!["sweep", "--out", out, "--grid", "speed=0.2:x:3"],
            "speed",
        ),
        (
            vec!["sweep", "--out", out, "--grid", "speed=[0.5,-1]"],
            "speed",
        ),
        (
            vec!["sweep", "--out", out, "--grid", "intervals=[20.5]"],
            "intervals",
        ),
        (
            vec![
                "sweep",
                "--out",
                out,
                "--grid",
                "speed=0.2:1:3",
                "--shard",
                "5/4",
            ],
            "shard",
        ),
        (
            vec![
                "sweep",
                "--out",
                out,
                "--grid",
                "speed=0.2:1:3",
                "--structures",
                "s1 q",
            ],
            "structures",
        ),
    ] {
        let o = gaitopt(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(word), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    // the shard defaults from Slurm's array variables
    let o = Command::new(exe())
        .args(["sweep", "--out", out, "--grid", "speed=0.2:1:3"])
        .env("SLURM_ARRAY_TASK_ID", "5")
        .env("SLURM_ARRAY_TASK_COUNT", "4")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("shard") && err.contains("SLURM_ARRAY_TASK_ID"),
        "{err}"
    );
    // nothing was solved or written
    assert!(!d.join("sweep.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn config_sweep_table_and_any_numeric_field() {
    let d = common::scratch("sweep-config");
    let cfg = d.join("map.toml");
    std::fs::write(
        &cfg,
        "speed = 0.4\nstride_length = 1.0\nintervals = 20\nstarts = 1\n\
         structure = \"s1 d s2 d\"\n\
         [sweep]\nstructures = \"auto\"\n[sweep.grid]\nmax_leg_force = [2.5, 3.0]\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = gaitopt(&[
        "sweep",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = records(&out);
    assert_eq!(r.len(), 2);
    assert_eq!(r[0].values, vec![2.5]);
    // the base spec's fixed structure is the only one solved
    assert!(r
        .iter()
        .all(|p| p.rows.len() == 1 && p.rows[0].structure == "s1 d s2 d"));
    let csv = std::fs::read_to_string(out.join("points.csv")).unwrap();
    assert!(
        csv.starts_with("point_id,max_leg_force,structure,gait_class,status,cost,"),
        "{csv}"
    );
    // a bad [sweep] key is named
    std::fs::write(
        &cfg,
        "speed = 0.4\nstride_length = 1.0\n[sweep]\ngird = {}\n",
    )
    .unwrap();
    let o = gaitopt(&[
        "sweep",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sweep.gird"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn map_classes_resume_after_sigkill_and_shards_merge() {
    let root = common::scratch("sweep-e2e");
    let reference = reference_run(&root);
    resume_after_sigkill(&root, &reference);
    shards_merge(&root);
    let _ = std::fs::remove_dir_all(&root);
}

/// The uninterrupted sweep: its classes, continuation and files.
fn reference_run(root: &std::path::Path) -> Vec<Record> {
    // the uninterrupted reference
    let full = root.join("full");
    let o = sweep_into(&full, &[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let reference = records(&full);
    assert_eq!(reference.len(), 6);
    assert!(
        reference.iter().all(|r| r.rows.len() == 3),
        "three structures of auto"
    );
    // physics: walking at low V and small D, running at high V
    let at = |v: f64, d: f64| {
        reference
            .iter()
            .find(|r| r.values == vec![v, d])
            .unwrap_or_else(|| panic!("point {v} {d}"))
    };
    assert_eq!(winner_class(at(0.3, 0.8)), "walk");
    assert_eq!(winner_class(at(2.0, 0.8)), "run");
    assert_eq!(winner_class(at(2.0, 1.6)), "run");
    for r in &reference {
        assert_eq!(r.rows.iter().filter(|w| w.winner).count(), 1, "{}", r.id);
        assert!(full.join("gaits").join(format!("{}.json", r.id)).exists());
    }
    // continuation: the first point of the block is cold, later points
    // start warm from their predecessor; the seeds are gone at the end
    assert!(reference[0].position == 0 && reference[0].rows.iter().all(|w| !w.warm));
    assert!(
        reference
            .iter()
            .any(|r| r.rows.iter().any(|w| w.warm && w.winner)),
        "some winner from a warm start"
    );
    assert!(!full.join("warm").exists());
    let man: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(full.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(man["points"], 6);
    assert_eq!(man["continuation"]["enabled"], true);
    assert_eq!(man["grid"]["axes"][0]["field"], "speed");
    let g: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(full.join("gaits").join("p000000.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(g["speed"], 0.3);
    assert!(g["gait_class"].is_string() && g["samples"].is_object());
    let csv = std::fs::read_to_string(full.join("points.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 * 3);

    // a second run into the same directory without --resume is refused
    let o = sweep_into(&full, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));

    reference
}

/// A sweep killed mid-way resumes to the reference, torn line and all.
fn resume_after_sigkill(root: &std::path::Path, reference: &[Record]) {
    // SIGKILL mid-way, then resume
    let killed = root.join("killed");
    let mut a: Vec<&str> = GRID.to_vec();
    a.extend(["--out", killed.to_str().unwrap(), "--threads", "1"]);
    let mut child = Command::new(exe())
        .args(&a)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let jp = killed.join(journal::JOURNAL);
    let t0 = Instant::now();
    loop {
        let n = journal::read(&jp).map(|r| r.len()).unwrap_or(0);
        if n >= 2 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "sweep ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let partial = records(&killed);
    assert!(
        partial.len() >= 2 && partial.len() < 6,
        "{} points",
        partial.len()
    );
    // finished points are intact (same as the reference)
    let refs: Vec<Record> = partial
        .iter()
        .map(|p| reference.iter().find(|r| r.id == p.id).unwrap().clone())
        .collect();
    assert_same(&partial, &refs);
    // a torn last line, as if killed mid-write, is ignored and cut off
    {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new().append(true).open(&jp).unwrap();
        f.write_all(br#"{"id":"p000005","linear":5,"pos"#).unwrap();
    }
    let o = sweep_into(&killed, &["--resume"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let resumed = records(&killed);
    assert_same(&resumed, reference);
    // no duplicate lines in the journal
    let lines = std::fs::read_to_string(&jp).unwrap().lines().count();
    assert_eq!(lines, 6);
    assert_eq!(
        std::fs::read_to_string(killed.join("points.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 18
    );

    // --resume with other continuation settings is refused
    let o = sweep_into(&killed, &["--resume", "--cold"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("continuation differs"));
}

/// Shards merge to the cold reference; mismatched shards are refused.
fn shards_merge(root: &std::path::Path) {
    // Shards: 0/2 and 1/2 merge to the reference; one shard alone is
    // incomplete. A shard's first point has no neighbour and starts cold,
    // so shards equal a single run bit for bit only without continuation.
    let cold_ref = root.join("cold");
    let o = sweep_into(&cold_ref, &["--cold"]);
    assert_eq!(o.status.code(), Some(0));
    let reference = records(&cold_ref);
    assert!(reference.iter().all(|r| r.rows.iter().all(|w| !w.warm)));
    let s0 = root.join("s0");
    let s1 = root.join("s1");
    for (d, s) in [(&s0, "0/2"), (&s1, "1/2")] {
        let o = sweep_into(d, &["--shard", s, "--cold"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(records(d).len(), 3);
    }
    // the same shard from Slurm's variables (a 1-based array: TASK_MIN = 1)
    let s1_env = root.join("s1_env");
    let mut a: Vec<&str> = GRID.to_vec();
    a.extend(["--out", s1_env.to_str().unwrap(), "--cold"]);
    let o = Command::new(exe())
        .args(&a)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_same(&records(&s1_env), &records(&s1));
    let merged = root.join("merged");
    let o = gaitopt(&[
        "sweep",
        "merge",
        merged.to_str().unwrap(),
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_same(&records(&merged), &reference);
    assert_eq!(std::fs::read_dir(merged.join("gaits")).unwrap().count(), 6);
    let part = root.join("part");
    let o = gaitopt(&[
        "sweep",
        "merge",
        part.to_str().unwrap(),
        s0.to_str().unwrap(),
        s0.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("missing") && err.contains("duplicate"),
        "{err}"
    );
    // a different sweep does not merge
    let other = root.join("other");
    let mut a: Vec<&str> = GRID.to_vec();
    a[2] = "speed=[0.3,1.0,2.5]";
    a.extend(["--out", other.to_str().unwrap(), "--shard", "1/2"]);
    let o = gaitopt(&a);
    assert_eq!(o.status.code(), Some(0));
    // merging shard 0 with `second` is refused (exit 2) saying `why`
    let refused = |second: &std::path::Path, why: &str| {
        let o = gaitopt(&[
            "sweep",
            "merge",
            part.to_str().unwrap(),
            s0.to_str().unwrap(),
            second.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(why), "{err}");
    };
    refused(&other, "grids differ");
    // nor a continuation shard with a cold one
    let warm_s1 = root.join("warm_s1");
    let o = sweep_into(&warm_s1, &["--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(0));
    refused(&warm_s1, "continuation differs");
}

#[test]
fn failed_points_are_rows_with_their_status() {
    let d = common::scratch("sweep-fail");
    let o = gaitopt(&[
        "sweep",
        "--out",
        d.to_str().unwrap(),
        "--grid",
        "max_leg_force=[0.3,3.0]",
        "--grid",
        "max_iterations=[3,3000]",
        "--speed",
        "0.4",
        "--stride",
        "1.0",
        "--intervals",
        "20",
        "--starts",
        "1",
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let r = records(&d);
    assert_eq!(r.len(), 4);
    assert!(r.iter().all(|p| p.rows.len() == 3));
    let at = |f: f64, it: f64| r.iter().find(|p| p.values == vec![f, it]).unwrap();
    // F_max = 0.3 body weights cannot carry the body: infeasible
    assert!(at(0.3, 3000.0)
        .rows
        .iter()
        .all(|w| w.status == "infeasible" && !w.winner));
    // three iterations are too few to converge from a cold start (the first
    // point of the snake order)
    assert!(at(0.3, 3.0)
        .rows
        .iter()
        .all(|w| w.status == "not_converged" && w.cost.is_none() && w.message.is_some()));
    let ok = at(3.0, 3000.0);
    assert_eq!(ok.rows.iter().filter(|w| w.winner).count(), 1);
    // (3.0, 3) comes after (3.0, 3000), the same NLP: started warm from
    // its optimum, primal and duals, it converges at once to that optimum
    // (1 iteration smoothed; up to 3 exact, whose slacks on e = 0 restart
    // at the warm bound push)
    for (w, o) in at(3.0, 3.0).rows.iter().zip(&ok.rows) {
        assert!(w.warm && w.status == "converged", "{w:?}");
        assert!(w.iterations.unwrap() <= 3, "{w:?}");
        let (a, b) = (w.cost.unwrap(), o.cost.unwrap());
        // the exact cost is complementarity-limited: the restart at
        // μ₀ = 1e-6 moves each of the ~500 active work-slack rows by
        // O(μ₀/λ), about 1e-5 of the cost; smoothed, the bound is the KKT
        // tolerance (1e-8 scaled), 1e-6 of the cost
        assert!((a - b).abs() <= 1e-5 * b, "{a} vs {b}");
    }
    assert_eq!(
        std::fs::read_dir(d.join("gaits")).unwrap().count(),
        2,
        "only the converged points have a gait"
    );
    let csv = std::fs::read_to_string(d.join("points.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 12);
    assert!(csv.contains(",infeasible,") && csv.contains(",not_converged,"));
    let _ = std::fs::remove_dir_all(&d);
}
