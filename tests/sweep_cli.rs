//! `gaitopt sweep` front end: an interrupted (SIGINT) sweep exits 130,
//! journals only whole points and `--resume` completes it to the table of an
//! uninterrupted run; the plots of a real sweep name every winning class
//! once in the legend; bad input exits 2 naming the field.

mod common;

use gaitopt_sweep::journal::{self, Record};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_gaitopt")
}

/// A command without any array engine's shard variables.
fn cmd() -> Command {
    let mut c = Command::new(exe());
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
        "GAITOPT_SHARD_COUNT",
    ] {
        c.env_remove(v);
    }
    c
}

fn gaitopt(args: &[&str]) -> std::process::Output {
    cmd().args(args).output().expect("run gaitopt")
}

/// A 3 × 3 (V, D) telescoping work-cost map: walks at low V, runs at high V.
/// The paper's smoothed cost (ε = 0.01): at 20 intervals its optima are
/// resolved, while the exact cost's long-stride walks are not, and a
/// resumed run could then end on another of their local optima (see
/// `tests/sweep_boundary.rs`).
const GRID: [&str; 11] = [
    "sweep",
    "--grid",
    "speed=[0.3,1.0,2.0]",
    "--grid",
    "stride_length=[0.8,1.2,1.6]",
    "--intervals",
    "20",
    "--starts",
    "1",
    "--smoothing",
    "0.01",
];

fn args_for<'a>(dir: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a: Vec<&str> = GRID.to_vec();
    a.extend(["--out", dir.to_str().unwrap()]);
    a.extend(extra);
    a
}

fn records(dir: &Path) -> Vec<Record> {
    let mut r = journal::read(&dir.join(journal::JOURNAL)).unwrap();
    r.sort_by_key(|r| r.linear);
    r
}

/// Same points and rows (structure, status, class, winner); costs within
/// `tol` relative (1e-6 for a resumed run: a resumed point may start from
/// another neighbour than in the uninterrupted run; both converge to the
/// KKT tolerance 1e-8).
fn assert_same(a: &[Record], b: &[Record], tol: f64) {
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
                (Some(c), Some(d)) => assert!(
                    (c - d).abs() <= tol * c.abs().max(d.abs()),
                    "{}: {c} vs {d}",
                    p.id
                ),
                (None, None) => {}
                other => panic!("{}: {other:?}", p.id),
            }
        }
    }
}

/// The contents of an SVG's `<text>` elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn count(texts: &[String], s: &str) -> usize {
    texts.iter().filter(|t| *t == s).count()
}

const CLASSES: [&str; 7] = [
    "walk",
    "run",
    "grounded_run",
    "skip",
    "gallop",
    "hop",
    "other",
];

#[test]
fn sigint_then_resume_equals_uninterrupted_and_plots_name_each_class() {
    let root = common::scratch("sweep-cli-e2e");
    let full = root.join("full");
    let o = gaitopt(&args_for(&full, &["--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let reference = records(&full);
    assert_eq!(reference.len(), 9);

    // the phase diagram: one legend entry per winning class present
    let svg = std::fs::read_to_string(full.join("plots").join("phase.svg")).unwrap();
    let winners: std::collections::BTreeSet<String> = reference
        .iter()
        .filter_map(|r| r.rows.iter().find(|w| w.winner)?.gait_class.clone())
        .collect();
    assert!(
        winners.contains("walk") && winners.contains("run"),
        "{winners:?}"
    );
    let t = texts(&svg);
    for c in CLASSES {
        assert_eq!(
            count(&t, c),
            winners.contains(c) as usize,
            "legend entries of {c}"
        );
    }
    assert_eq!(
        count(&t, "speed (non-dimensional: leg length, mass, g = 1)"),
        1
    );
    assert_eq!(
        count(
            &t,
            "stride_length (non-dimensional: leg length, mass, g = 1)"
        ),
        1
    );
    // one cell per point with a winner (class colours at opacity 0.55), and
    // the legend's swatches
    let with_winner = reference
        .iter()
        .filter(|r| r.rows.iter().any(|w| w.winner))
        .count();
    assert_eq!(
        svg.matches("opacity=\"0.55\"").count(),
        with_winner + winners.len()
    );
    // a class letter in every cell (3 × 3 cells, big enough) and in its
    // legend swatch: the map reads without its colours
    for (c, letter) in [("walk", "W"), ("run", "R"), ("grounded_run", "G")] {
        let cells = reference
            .iter()
            .filter(|r| {
                r.rows
                    .iter()
                    .any(|w| w.winner && w.gait_class.as_deref() == Some(c))
            })
            .count();
        assert_eq!(
            count(&t, letter),
            cells + (cells > 0) as usize,
            "letters {letter}"
        );
    }
    // `sweep plot` rewrites the same file
    std::fs::remove_file(full.join("plots").join("phase.svg")).unwrap();
    let o = gaitopt(&["sweep", "plot", full.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(full.join("plots").join("phase.svg")).unwrap(),
        svg
    );

    // SIGINT once two points are journaled
    let killed = root.join("int");
    let mut child = cmd()
        .args(args_for(&killed, &["--threads", "1"]))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let jp = killed.join(journal::JOURNAL);
    let t0 = Instant::now();
    while journal::read(&jp).map(|r| r.len()).unwrap_or(0) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(300), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "sweep ended before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted") && err.contains("--resume"),
        "{err}"
    );
    let partial = records(&killed);
    assert!(
        partial.len() >= 2 && partial.len() < 9,
        "{} points",
        partial.len()
    );
    // only whole points were journaled: no cancelled row
    assert!(partial
        .iter()
        .all(|p| p.rows.iter().all(|r| r.status != "cancelled")));
    // the journal was flushed to the tables
    let csv = std::fs::read_to_string(killed.join("points.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * partial.len());
    let o = gaitopt(&args_for(&killed, &["--resume", "--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_same(&records(&killed), &reference, 1e-6);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn resume_keeps_the_continuation_a_sweep_was_started_with() {
    // A sweep started by an older gaitopt (other continuation defaults:
    // nets every 10, no predictor) and cut short: `--resume` without
    // continuation flags finishes it with the directory's own settings, to
    // the same table as an uninterrupted run with those settings; a flag
    // that asks for other settings is a contradiction, exit 2.
    let fresh = common::scratch("sweep-cli-resume-fresh");
    let o = gaitopt(&args_for(&fresh, &["--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fresh.join("sweep.json")).unwrap()).unwrap();
    let old =
        serde_json::json!({"enabled": true, "block": 20, "net_every": 10, "predictor": false});
    m["continuation"] = old.clone();
    let with_old_manifest = |name: &str| {
        let d = common::scratch(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("sweep.json"), serde_json::to_string(&m).unwrap()).unwrap();
        d
    };
    // the uninterrupted run with the old settings: its manifest alone, resumed
    let whole = with_old_manifest("sweep-cli-resume-whole");
    let o = gaitopt(&args_for(&whole, &["--resume", "--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // cut after its first four points
    let cut = with_old_manifest("sweep-cli-resume-cut");
    let journal = std::fs::read_to_string(whole.join(journal::JOURNAL)).unwrap();
    let kept: Vec<&str> = journal.lines().take(4).collect();
    std::fs::write(cut.join(journal::JOURNAL), kept.join("\n") + "\n").unwrap();

    let o = gaitopt(&args_for(&cut, &["--resume", "--block", "5", "--quiet"]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("continuation differs"), "{err}");

    let o = gaitopt(&args_for(&cut, &["--resume"]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("keeps") && err.contains("net every 10"),
        "{err}"
    );
    let after: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(after["continuation"], old);
    // nothing lost: every point, every structure's row and status. The
    // truncated directory has no continuation seed of its last point (an
    // interrupted sweep would), so the next point starts cold and may end
    // on another local optimum of a losing structure: the winners must
    // agree as the continuation benchmark requires (class, cost ≤ 0.1 %).
    let (a, b) = (records(&whole), records(&cut));
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(&b) {
        assert_eq!((&p.id, p.rows.len()), (&q.id, q.rows.len()));
        for (x, y) in p.rows.iter().zip(&q.rows) {
            assert_eq!(
                (&x.structure, &x.status),
                (&y.structure, &y.status),
                "{}",
                p.id
            );
        }
        let win = |r: &Record| {
            let w = r.rows.iter().find(|w| w.winner).expect("a winner");
            (w.gait_class.clone(), w.cost.expect("a winner's cost"))
        };
        let ((ca, xa), (cb, xb)) = (win(p), win(q));
        assert_eq!(ca, cb, "{}", p.id);
        assert!((xa - xb).abs() <= 1e-3 * xa.abs(), "{}: {xa} vs {xb}", p.id);
    }
}

#[test]
fn one_axis_sweep_plots_cost_of_transport_per_class() {
    let d = common::scratch("sweep-cli-oneaxis");
    let o = gaitopt(&[
        "sweep",
        "--grid",
        "speed=[0.3,2.0]",
        "--stride",
        "1.0",
        "--intervals",
        "20",
        "--starts",
        "1",
        "--out",
        d.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let svg = std::fs::read_to_string(d.join("plots").join("cot.svg")).unwrap();
    let classes: std::collections::BTreeSet<String> = records(&d)
        .iter()
        .flat_map(|r| r.rows.iter().filter_map(|w| w.gait_class.clone()))
        .collect();
    let t = texts(&svg);
    for c in CLASSES {
        assert_eq!(count(&t, c), classes.contains(c) as usize, "{c}");
    }
    // stride_length is not a column beside the axes: no optimal-stride plot, said so
    assert!(!d.join("plots").join("stride.svg").exists());
    assert!(err.contains("stride_length"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let d = common::scratch("sweep-cli-bad");
    let out = d.to_str().unwrap();
    // the bad-input cases are in tests/sweep.rs; here the options
    // this file's features added
    for (args, word) in [
        // a zero continuation block, and --block with --cold (contradictory)
        (
            vec![
                "sweep",
                "--out",
                out,
                "--grid",
                "speed=[0.3]",
                "--block",
                "0",
            ],
            "block",
        ),
        (
            vec![
                "sweep",
                "--out",
                out,
                "--grid",
                "speed=[0.3]",
                "--cold",
                "--block",
                "3",
            ],
            "--cold",
        ),
    ] {
        let o = gaitopt(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(word), "{args:?}: {err}");
    }
    // a Kubernetes index without its count, and one out of range
    for (env, word) in [
        (vec![("JOB_COMPLETION_INDEX", "1")], "GAITOPT_SHARD_COUNT"),
        (
            vec![("JOB_COMPLETION_INDEX", "4"), ("GAITOPT_SHARD_COUNT", "4")],
            "JOB_COMPLETION_INDEX",
        ),
    ] {
        let o = cmd()
            .args(["sweep", "--out", out, "--grid", "speed=0.2:1:3"])
            .envs(env.clone())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{env:?}: {err}");
        assert!(
            err.contains("shard") && err.contains(word),
            "{env:?}: {err}"
        );
    }
    // `sweep plot` of a directory that is no sweep
    let o = gaitopt(&["sweep", "plot", out]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sweep.json"), "{err}");
    assert!(!d.join("sweep.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_preset_parses_and_states_its_size() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/sweeps");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("toml") {
            continue;
        }
        n += 1;
        let text = std::fs::read_to_string(&p).unwrap();
        // the preset's comment states its cost: "# cost: N points × S structures"
        let stated = text
            .lines()
            .find_map(|l| l.strip_prefix("# cost: "))
            .unwrap_or_else(|| panic!("{}: no `# cost:` line", p.display()));
        let words: Vec<&str> = stated.split_whitespace().collect();
        let (points, structures): (usize, usize) =
            (words[0].parse().unwrap(), words[3].parse().unwrap());
        assert_eq!(
            (words[1], words[2], words[4]),
            ("points", "×", "structures")
        );
        let o = gaitopt(&["sweep", "--config", p.to_str().unwrap(), "--dry-run"]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}: {}",
            p.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            out.contains(&format!(
                "dry run: {points} points × {structures} structures = {} solves",
                points * structures
            )),
            "{}: states {stated}, is {out}",
            p.display()
        );
    }
    assert_eq!(n, 6, "the six sweep presets");
    // a dry run writes nothing and still rejects bad input
    let o = gaitopt(&["sweep", "--grid", "sped=[1]", "--dry-run"]);
    assert_eq!(o.status.code(), Some(2));
}
