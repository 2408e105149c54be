//! `gaitopt view`: a gait JSON becomes one self-contained page; bad input (a
//! non-gait JSON, a truncated file, an empty or non-sweep directory, a
//! failure record, a missing file; for a sweep directory a bad manifest or
//! a corrupt or missing points.csv) exits 2 with a message naming what is
//! wrong, and never panics. The page itself is tested in a browser by
//! tests/viewer (pytest + chromium).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gaitopt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args(args)
        .output()
        .expect("run gaitopt")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A real gait (fig. 4a at 16 intervals, one start): JSON and HTML.
fn solve(dir: &Path) -> PathBuf {
    let json = dir.join("gait.json");
    let out = gaitopt(&[
        "solve",
        "--intervals",
        "16",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "--quiet",
        "--json",
        s(&json),
        "--html",
        s(&dir.join("solve.html")),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    json
}

fn expect_bad(args: &[&str], words: &[&str]) {
    let out = gaitopt(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn view_writes_a_self_contained_page_with_the_json_inlined() {
    let dir = common::scratch("view-good");
    let json = solve(&dir);
    let html = dir.join("view.html");
    let out = gaitopt(&["view", s(&json), "-o", s(&html)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(&html).unwrap();
    // no network: nothing is loaded from anywhere (the SVG namespace is a name, not a fetch)
    let code = page.replace("http://www.w3.org/2000/svg", "");
    for bad in ["http://", "https://", "src=", "<link", "import(", "fetch("] {
        assert!(!code.contains(bad), "page has `{bad}`");
    }
    // the inlined data is the JSON, whitespace removed
    let start = page
        .find(r#"<script type="application/json" id="gait-data">"#)
        .unwrap();
    let body = &page[start..];
    let body = &body[body.find('>').unwrap() + 1..];
    let data = &body[..body.find("</script>").unwrap()];
    let inlined: serde_json::Value = serde_json::from_str(data).unwrap();
    let orig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(inlined, orig);
    // solve --html writes the same data
    let solve_page = std::fs::read_to_string(dir.join("solve.html")).unwrap();
    assert!(solve_page.contains(r#"id="gait-data""#) && solve_page.contains("window.gaitViewer"));
    // solve --out writes gait.html beside gait.json
    let out_dir = dir.join("out");
    let out = gaitopt(&[
        "solve",
        "--intervals",
        "16",
        "--starts",
        "1",
        "--structure",
        "s1 f s2 f",
        "--speed",
        "1.2",
        "--stride",
        "2.8",
        "--quiet",
        "--out",
        s(&out_dir),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out_page = std::fs::read_to_string(out_dir.join("gait.html")).unwrap();
    assert!(out_page.contains("s1 f s2 f") && out_page.contains("window.gaitViewer"));
    // default output: the input with extension .html
    let out = gaitopt(&["view", s(&json), "--quiet"]);
    assert!(out.status.success());
    assert!(dir.join("gait.html").is_file());
}

#[test]
fn a_claim_with_script_tags_cannot_break_out_of_the_data_element() {
    let dir = common::scratch("view-escape");
    let json = solve(&dir);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    v["spec"]["meta"] = serde_json::json!({"name": "<b>x</b>", "figure": "1", "claim": "</script><script>alert(1)</script><!--"});
    std::fs::write(&json, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let html = dir.join("x.html");
    let out = gaitopt(&["view", s(&json), "-o", s(&html)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(&html).unwrap();
    assert_eq!(
        page.matches("</script>").count(),
        2,
        "only the two real script ends"
    );
    assert!(!page.contains("alert(1)</script>") && !page.contains("<b>x</b>"));
    assert!(
        page.contains("&lt;b&gt;x&lt;/b&gt; (fig. 1)"),
        "title escaped"
    );
}

#[test]
fn bad_input_exits_2_with_a_message_naming_what_is_wrong() {
    let dir = common::scratch("view-bad");
    let json = solve(&dir);
    let text = std::fs::read_to_string(&json).unwrap();
    let out = |n: &str| dir.join(n);

    let not_gait = out("config.json");
    std::fs::write(&not_gait, r#"{"speed": 0.4, "stride_length": 1.3}"#).unwrap();
    expect_bad(
        &["view", s(&not_gait), "-o", s(&out("a.html"))],
        &["config.json", "not a gait result", "samples"],
    );

    let array = out("array.json");
    std::fs::write(&array, "[1, 2, 3]").unwrap();
    expect_bad(&["view", s(&array)], &["not a gait result", "array"]);

    let truncated = out("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    expect_bad(
        &["view", s(&truncated), "-o", s(&out("b.html"))],
        &["truncated.json", "not valid JSON", "truncated"],
    );

    let empty_file = out("empty.json");
    std::fs::write(&empty_file, "").unwrap();
    expect_bad(&["view", s(&empty_file)], &["not valid JSON"]);

    let csv = out("gait.csv");
    std::fs::write(&csv, "t,x\n0,0\n").unwrap();
    expect_bad(&["view", s(&csv)], &["not valid JSON"]);

    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["samples"]["y"][3] = serde_json::Value::Null; // a NaN written by serde
    let nan = out("nan.json");
    std::fs::write(&nan, v.to_string()).unwrap();
    expect_bad(&["view", s(&nan)], &["samples.y[3]", "finite number"]);

    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["samples"]["leg_force_2"].as_array_mut().unwrap().pop();
    let short = out("short.json");
    std::fs::write(&short, v.to_string()).unwrap();
    expect_bad(&["view", s(&short)], &["samples.leg_force_2", "entries"]);

    let failed = out("failed.json");
    std::fs::write(
        &failed,
        r#"{"status": "infeasible", "message": "infeasible: no start found a gait", "spec": {}}"#,
    )
    .unwrap();
    expect_bad(&["view", s(&failed)], &["holds no gait", "infeasible"]);

    let empty_dir = out("empty-dir");
    std::fs::create_dir_all(&empty_dir).unwrap();
    expect_bad(
        &["view", s(&empty_dir)],
        &["empty-dir", "not a sweep", "empty"],
    );
    // a solve --out directory: not a sweep, and the message points at its gait
    expect_bad(&["view", s(&dir)], &["not a sweep", "gait.json"]);

    let sweep = out("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    std::fs::write(sweep.join("sweep.json"), "{}").unwrap();
    expect_bad(
        &["view", s(&sweep)],
        &["sweep directory", "manifest", "sweep.json"],
    );

    expect_bad(
        &["view", s(&out("missing.json"))],
        &["missing.json", "cannot read"],
    );
    expect_bad(&["view", s(&json), "-o", s(&json)], &["overwrite"]);
    // nothing was written for any bad input
    for n in ["a.html", "b.html"] {
        assert!(!out(n).exists(), "{n} written");
    }
}

/// A tiny real sweep (2 × 2 points, walking only, 16 intervals, one start).
fn tiny_sweep(dir: &Path) {
    tiny_sweep_with(dir, &[]);
}

fn tiny_sweep_with(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        "--out",
        s(dir),
        "--intervals",
        "16",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "--grid",
        "speed=0.3:0.5:2",
        "--grid",
        "stride_length=0.8:1.0:2",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let out = gaitopt(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The JSON inlined in a sweep map page.
fn map_data(page: &str) -> serde_json::Value {
    let start = page
        .find(r#"<script type="application/json" id="sweep-data">"#)
        .expect("sweep-data element");
    let body = &page[start..];
    let body = &body[body.find('>').unwrap() + 1..];
    serde_json::from_str(&body[..body.find("</script>").unwrap()]).unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

#[test]
fn a_sweep_directory_gets_a_map_and_one_page_per_point() {
    let root = common::scratch("view-sweep-map");
    let dir = root.join("sweep");
    tiny_sweep(&dir);
    let out = gaitopt(&["view", s(&dir)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let page = std::fs::read_to_string(dir.join("map.html")).unwrap();
    let code = page.replace("http://www.w3.org/2000/svg", "");
    for bad in ["http://", "https://", "<link", "import(", "fetch("] {
        assert!(!code.contains(bad), "page has `{bad}`");
    }
    let data = map_data(&page);
    let points = data["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert!(data["missing"].as_array().unwrap().is_empty());
    // every point with a winner has its viewer page, holding the gait of
    // that point (the speed is inlined as the gait JSON has it)
    for p in points {
        let id = p["id"].as_str().unwrap();
        assert!(p["winner"].is_u64(), "{id} has no winner");
        assert_eq!(p["page"], format!("map-points/{id}.html"));
        let html = std::fs::read_to_string(dir.join(format!("map-points/{id}.html"))).unwrap();
        let gait: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("gaits/{id}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(gait["speed"].as_f64(), p["values"][0].as_f64(), "{id}");
        assert_eq!(
            gait["stride_length"].as_f64(),
            p["values"][1].as_f64(),
            "{id}"
        );
        assert!(html.contains("window.gaitViewer"), "{id}");
    }
    // -o elsewhere: the point pages go beside the map, named after it
    let other = root.join("elsewhere").join("vmap.html");
    let out = gaitopt(&["view", s(&dir), "-o", s(&other), "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
    assert!(root.join("elsewhere/vmap-points/p000003.html").is_file());
}

#[test]
fn a_broken_sweep_directory_is_named_in_an_error_or_shown_in_the_page() {
    let root = common::scratch("view-sweep-bad");
    let good = root.join("good");
    tiny_sweep(&good);
    let fresh = |name: &str| {
        let d = root.join(name);
        copy_dir(&good, &d);
        d
    };
    let csv_of = |d: &Path| std::fs::read_to_string(d.join("points.csv")).unwrap();

    // a corrupt number: exit 2 naming the file, the line and the column
    let d = fresh("corrupt");
    let text = csv_of(&d);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    let k = head.iter().position(|h| *h == "cost").unwrap();
    let mut cells: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    cells[k] = "abc".into();
    lines[2] = cells.join(",");
    std::fs::write(d.join("points.csv"), lines.join("\n") + "\n").unwrap();
    expect_bad(&["view", s(&d)], &["points.csv", "line 3", "`cost`", "abc"]);
    assert!(!d.join("map.html").exists());

    // a row cut short (a torn copy)
    let d = fresh("torn");
    let text = csv_of(&d);
    std::fs::write(d.join("points.csv"), &text[..text.len() - 40]).unwrap();
    expect_bad(&["view", s(&d)], &["points.csv"]);

    // no table at all
    let d = fresh("no-table");
    std::fs::remove_file(d.join("points.csv")).unwrap();
    expect_bad(&["view", s(&d)], &["points.csv"]);

    // a missing gait file: the map is written, the warning and the page name it
    let d = fresh("no-gait");
    std::fs::remove_file(d.join("gaits/p000001.json")).unwrap();
    let out = gaitopt(&["view", s(&d), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning") && err.contains("p000001.json"),
        "{err}"
    );
    let data = map_data(&std::fs::read_to_string(d.join("map.html")).unwrap());
    let p1 = &data["points"][1];
    assert_eq!(p1["id"], "p000001");
    assert!(p1["page"].is_null());
    assert!(p1["gait_problem"]
        .as_str()
        .unwrap()
        .contains("p000001.json"));
    assert!(data["problems"][0]
        .as_str()
        .unwrap()
        .contains("p000001.json"));

    // a point without rows (a shard not merged): shown as missing, named
    let d = fresh("missing-point");
    let text = csv_of(&d);
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("p000002,"))
        .collect();
    std::fs::write(d.join("points.csv"), kept.join("\n") + "\n").unwrap();
    let out = gaitopt(&["view", s(&d), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("1 of 4 grid points have no row") && err.contains("p000002"),
        "{err}"
    );
    let data = map_data(&std::fs::read_to_string(d.join("map.html")).unwrap());
    assert_eq!(data["missing"][0]["id"], "p000002");
    assert_eq!(data["points"].as_array().unwrap().len(), 3);
    // its cell is empty in the slice (never given a class)
    let ny = 2;
    let cells = data["slices"][0]["cells"].as_array().unwrap();
    assert!(cells[ny].is_null(), "{cells:?}");
}

#[test]
fn a_shard_directory_misses_no_point_of_its_own_shard() {
    // shard 0 of 2 with blocks of 2 points holds the first two points of the
    // snake order; the other shard's points are not "missing" from it
    let root = common::scratch("view-sweep-shard");
    let dir = root.join("shard0");
    tiny_sweep_with(&dir, &["--shard", "0/2", "--block", "2"]);
    let out = gaitopt(&["view", s(&dir), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("no row"), "{err}");
    let data = map_data(&std::fs::read_to_string(dir.join("map.html")).unwrap());
    assert_eq!(data["points"].as_array().unwrap().len(), 2);
    assert!(data["missing"].as_array().unwrap().is_empty());
    assert_eq!(data["shard"], "0/2");
    // a journaled point taken out of the shard's table is missing, by name
    let text = std::fs::read_to_string(dir.join("points.csv")).unwrap();
    let first = data["points"][0]["id"].as_str().unwrap().to_string();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with(&format!("{first},")))
        .collect();
    std::fs::write(dir.join("points.csv"), kept.join("\n") + "\n").unwrap();
    let out = gaitopt(&["view", s(&dir), "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1 of 2 grid points have no row") && err.contains(&first),
        "{err}"
    );
}
