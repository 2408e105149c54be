//! The claims the `--help` texts make, checked against what the commands
//! do: every flag a help lists is accepted and no other, the cases `bench`
//! lists are the ones it runs, every flag `library build` lists works
//! there, and the defaults the problem flags state are the spec's.

mod common;

use gaitopt::spec::ProblemSpec;
use std::collections::{BTreeMap, BTreeSet};
use std::process::{Command, Output};

fn gaitopt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The long help of a subcommand path (`[]` for the top level).
fn help(path: &[&str]) -> String {
    let mut args = path.to_vec();
    args.push("--help");
    let o = gaitopt(&args);
    assert!(o.status.success(), "{path:?} --help: {}", stderr(&o));
    stdout(&o)
}

/// One option a long help lists: its name, whether it takes a value, the
/// flag it is an alias of, and its whole text (whitespace collapsed).
#[derive(Debug, Clone)]
struct Listed {
    takes_value: bool,
    alias_of: Option<String>,
    text: String,
}

/// Whether `line` starts an option (`  -q, --quiet`, `      --speed
/// <SPEED>`), and its text after the dashes; descriptions are indented
/// further, and may mention flags.
fn option_start(line: &str) -> Option<&str> {
    if let Some(r) = line.strip_prefix("      --") {
        return Some(r);
    }
    let b = line.as_bytes();
    let short = b.len() > 8
        && line.starts_with("  -")
        && b[3].is_ascii_alphabetic()
        && &line[4..8] == ", --";
    short.then(|| &line[8..])
}

/// The options a long help lists, visible aliases (`[alias: --k]`,
/// `[aliases: --a, --b]`) included, without `--help` and `--version`.
fn flags(help: &str) -> BTreeMap<String, Listed> {
    let mut blocks: Vec<(String, bool, String)> = Vec::new();
    for line in help.lines() {
        if let Some(rest) = option_start(line) {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            let takes_value = rest[name.len()..].trim_start().starts_with('<');
            blocks.push((name, takes_value, rest.to_string()));
        } else if let Some(b) = blocks.last_mut() {
            if line.starts_with(' ') {
                b.2.push(' ');
                b.2.push_str(line);
            } else {
                // a heading or the end of the options
                blocks.push((String::new(), false, String::new()));
            }
        }
    }
    let mut out = BTreeMap::new();
    for (name, takes_value, text) in blocks {
        if name.is_empty() || name == "help" || name == "version" {
            continue;
        }
        let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
        for part in text.split('[').skip(1) {
            let Some(list) = part
                .strip_prefix("alias: ")
                .or_else(|| part.strip_prefix("aliases: "))
            else {
                continue;
            };
            for a in list.split(']').next().unwrap_or("").split(',') {
                if let Some(a) = a.trim().strip_prefix("--") {
                    out.insert(
                        a.to_string(),
                        Listed {
                            takes_value,
                            alias_of: Some(name.clone()),
                            text: text.clone(),
                        },
                    );
                }
            }
        }
        out.insert(
            name,
            Listed {
                takes_value,
                alias_of: None,
                text,
            },
        );
    }
    out
}

/// The subcommands a help lists under `Commands:` (without `help`).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect()
}

/// Every command path, found by walking the helps from the top.
fn command_paths() -> Vec<Vec<String>> {
    let mut todo = vec![Vec::<String>::new()];
    let mut all = Vec::new();
    while let Some(p) = todo.pop() {
        let args: Vec<&str> = p.iter().map(String::as_str).collect();
        for c in subcommands(&help(&args)) {
            let mut q = p.clone();
            q.push(c);
            todo.push(q);
        }
        if !p.is_empty() {
            all.push(p);
        }
    }
    all.sort();
    all
}

#[test]
fn every_command_accepts_exactly_the_flags_its_help_lists() {
    let paths = command_paths();
    let names: Vec<String> = paths.iter().map(|p| p.join(" ")).collect();
    for want in [
        "solve",
        "bench",
        "bench sweep",
        "library build",
        "sweep merge",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    let listed: Vec<BTreeMap<String, Listed>> = paths
        .iter()
        .map(|p| flags(&help(&p.iter().map(String::as_str).collect::<Vec<_>>())))
        .collect();
    let every: BTreeSet<&String> = listed.iter().flat_map(|f| f.keys()).collect();
    assert!(every.len() > 60, "too few flags parsed: {every:?}");
    for (p, mine) in paths.iter().zip(&listed) {
        for flag in &every {
            let mut args: Vec<&str> = p.iter().map(String::as_str).collect();
            let f = format!("--{flag}");
            args.push(&f);
            let takes_value =
                |l: &BTreeMap<String, Listed>| l.get(*flag).is_some_and(|f| f.takes_value);
            if takes_value(mine) || (!mine.contains_key(*flag) && listed.iter().any(takes_value)) {
                args.push("1");
            }
            // a listed flag parses (clap then prints the help); another is
            // refused as unknown, exit 2
            args.push("--help");
            let o = gaitopt(&args);
            let err = stderr(&o);
            if mine.contains_key(*flag) {
                assert!(
                    !err.contains("unexpected argument"),
                    "{args:?}: a listed flag is refused: {err}"
                );
            } else {
                assert_eq!(
                    o.status.code(),
                    Some(2),
                    "{args:?}: an unlisted flag is accepted"
                );
                assert!(err.contains("unexpected argument"), "{args:?}: {err}");
            }
        }
    }
}

#[test]
fn bench_lists_exactly_the_cases_it_runs() {
    let h = help(&["bench"]);
    // the cases section of the long help
    let section: Vec<String> = h
        .lines()
        .skip_while(|l| !l.starts_with("Cases (--case NAME):"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    // `--case`'s possible values
    let possible: Vec<String> = h
        .split("[possible values: ")
        .nth(1)
        .and_then(|s| s.split(']').next())
        .expect("--case lists its possible values")
        .split(',')
        .map(|s| s.split_whitespace().collect::<String>())
        .collect();
    // the one-line help of `gaitopt --help`
    let top = help(&[]);
    let line = top
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("bench "))
        .take_while(|l| !l.trim_start().starts_with("reproduce "))
        .collect::<Vec<_>>()
        .join(" ");
    // what `bench` runs: the case column of its rows
    let o = gaitopt(&[
        "bench",
        "--skip-search",
        "--starts",
        "1",
        "--repeat",
        "1",
        "--intervals",
        "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ran: Vec<String> = stdout(&o)
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert!(ran.len() >= 5, "{ran:?}");
    assert_eq!(
        section, ran,
        "the cases `bench --help` lists vs the ones it ran"
    );
    assert_eq!(possible, ran, "`--case` possible values vs the cases run");
    for c in &ran {
        assert!(
            line.contains(c.as_str()),
            "`gaitopt --help` does not name {c}: {line}"
        );
    }
    let defined: Vec<&str> = gaitopt_cli::bench::cases().iter().map(|c| c.name).collect();
    assert_eq!(defined, ran);
}

/// A tiny 1-D speed sweep for `library build --sweep`.
fn tiny_sweep(dir: &std::path::Path) {
    let o = gaitopt(&[
        "sweep",
        "--grid",
        "speed=[0.3,0.35]",
        "--stride",
        "0.9",
        "--intervals",
        "8",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `library build` samples of the model, cost and swing-cost flags.
fn model_and_cost_samples<'a>(samples: &mut BTreeMap<&'a str, Vec<&'a str>>) {
    macro_rules! add {
        ($flag:expr, $args:expr $(,)?) => {
            samples.insert($flag, $args.to_vec())
        };
    }
    add!("config", &["--config", "config/cases/fig04a_walk.toml"]);
    add!("model", &["--model", "kneed"]);
    add!(
        "stiffness",
        &["--model", "springy-telescoping", "--stiffness", "16"],
    );
    add!(
        "knee-regularization",
        &["--model", "kneed", "--knee-regularization", "1e-6"],
    );
    add!("cost", &["--cost", "force-power"]);
    add!("beta", &["--cost", "force-power", "--beta", "2"]);
    add!("g", &["--cost", "generalized", "--g", "v^2"]);
    add!(
        "g-constant",
        &["--cost", "generalized", "--g-constant", "0.1"],
    );
    add!("swing-cost", &["--swing-cost", "bang-coast-bang"]);
    add!(
        "swing-foot-mass",
        &[
            "--swing-cost",
            "bang-coast-bang",
            "--swing-foot-mass",
            "0.1"
        ],
    );
    add!(
        "swing-coefficient",
        &["--swing-cost", "power-law", "--swing-coefficient", "0.1"],
    );
    add!(
        "swing-exponent",
        &[
            "--swing-cost",
            "power-law",
            "--swing-coefficient",
            "0.1",
            "--swing-exponent",
            "3",
        ],
    );
}

#[test]
fn every_flag_library_build_lists_works_there() {
    let dir = common::scratch("help-library");
    let sweep = dir.join("sweep");
    tiny_sweep(&sweep);
    let cache = dir.join("lib.json");
    let sweep_s = sweep.to_str().unwrap().to_string();
    let cache_s = cache.to_str().unwrap().to_string();
    let robot = ["--leg-length-m", "0.9", "--body-mass-kg", "30"];
    // per flag: the arguments that use it, with what it needs beside it
    let mut samples: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    macro_rules! add {
        ($flag:expr, $args:expr $(,)?) => {
            samples.insert($flag, $args.to_vec())
        };
    }
    model_and_cost_samples(&mut samples);
    add!(
        "f0",
        &["--force-velocity", "linear", "--f0", "3", "--vmax", "2"],
    );
    add!(
        "vmax",
        &["--force-velocity", "linear", "--f0", "3", "--vmax", "2"],
    );
    add!(
        "force-velocity",
        &["--force-velocity", "linear", "--f0", "3", "--vmax", "2"],
    );
    add!(
        "curvature",
        &[
            "--cost",
            "minetti-alexander",
            "--f0",
            "3",
            "--vmax",
            "2",
            "--curvature",
            "4",
        ],
    );
    add!(
        "max-knee-moment",
        &["--model", "kneed", "--max-knee-moment", "1"],
    );
    add!("lmin", &["--lmin", "0.8"]);
    add!("force-rate-max", &["--force-rate-max", "20"]);
    add!("force-accel-max", &["--force-accel-max", "100"]);
    add!("symmetric", &["--symmetric"]);
    add!("fmax", &["--fmax", "3"]);
    add!("lmax", &["--lmax", "1"]);
    add!("structure", &["--structure", "s1 d s2 d"]);
    add!("intervals", &["--intervals", "8"]);
    add!("double-intervals", &["--double-intervals", "4"]);
    add!("starts", &["--starts", "1"]);
    add!("seed", &["--seed", "1"]);
    add!("smoothing", &["--smoothing", "0.01"]);
    add!("b1", &["--b1", "1"]);
    add!("b2", &["--b2", "1"]);
    add!("min-stance-time", &["--min-stance-time", "0.01"]);
    add!("max-iter", &["--max-iter", "3000"]);
    add!("time-limit", &["--time-limit", "60"]);
    add!("leg-length-m", &robot);
    add!("body-mass-kg", &robot);
    let with_robot = |extra: &[&'static str]| [&robot[..], extra].concat();
    let g = with_robot(&["--gravity-mps2", "9.81"]);
    add!("gravity-mps2", &g);
    let u = with_robot(&["--units", "nondim"]);
    add!("units", &u);
    let sm = with_robot(&["--speeds-mps", "[0.9]"]);
    add!("speeds-mps", &sm);
    add!("speeds", &["--speeds", "[0.3]"]);
    add!("stride-law", &["--stride-law", "power:2.5:0.6"]);
    let st = with_robot(&["--stride-m", "0.81"]);
    add!("stride-m", &st);
    add!("cache", &["--cache", &cache_s]);
    add!("threads", &["--threads", "1"]);
    add!("quiet", &["--quiet"]);
    add!("sweep", &["--sweep", &sweep_s]);
    let base = [
        ("speeds", &["--speeds", "[0.3]"][..]),
        ("stride-law", &["--stride-law", "fixed:0.9"][..]),
        ("intervals", &["--intervals", "8"][..]),
        ("starts", &["--starts", "1"][..]),
        ("structure", &["--structure", "s1 d s2 d"][..]),
        ("quiet", &["--quiet"][..]),
    ];
    let listed = flags(&help(&["library", "build"]));
    for flag in ["speed", "stride", "stride-min", "stride-max", "speed-mps"] {
        assert!(!listed.contains_key(flag), "library build lists --{flag}");
    }
    for (flag, l) in &listed {
        // an alias is tried with its flag's sample, spelt its way
        let canonical = l.alias_of.as_deref().unwrap_or(flag);
        let sample: Vec<String> = samples
            .get(canonical)
            .unwrap_or_else(|| panic!("no sample for `library build --{canonical}`: add one"))
            .iter()
            .map(|a| {
                if *a == format!("--{canonical}") {
                    format!("--{flag}")
                } else {
                    a.to_string()
                }
            })
            .collect();
        let sample: Vec<&str> = sample.iter().map(String::as_str).collect();
        let mut args = vec!["library", "build"];
        // the base: one speed at a fixed stride, small and fast; a sweep
        // brings its own speeds and problem, a sample its own form of a
        // base flag
        if flag != "sweep" {
            for (f, a) in base {
                let replaced = sample.contains(&format!("--{f}").as_str())
                    || (f == "speeds" && sample.contains(&"--speeds-mps"))
                    || (f == "stride-law" && sample.contains(&"--stride-m"));
                if !replaced {
                    args.extend_from_slice(a);
                }
            }
        }
        args.extend(sample.iter().copied());
        let o = gaitopt(&args);
        let err = stderr(&o);
        assert!(
            o.status.success(),
            "{args:?}: exit {:?}: {err}",
            o.status.code()
        );
        if ["swing-coefficient", "swing-exponent"].contains(&canonical) {
            // a library's strides are fixed, where a power law of the stride
            // frequency is a constant: it works, and says so
            assert!(
                err.contains("`swing_cost` has no effect") && err.matches("warning").count() == 1,
                "{args:?}: {err}"
            );
        } else {
            assert!(!err.contains("warning"), "{args:?}: {err}");
        }
        assert!(
            stdout(&o).starts_with("library: "),
            "{args:?}: {}",
            stdout(&o)
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The first word of `[default: X]` of `flag` in a long help
/// (`0.39 without --config` states 0.39).
fn stated_default(help: &str, flag: &str) -> Option<String> {
    let text = flags(help).get(flag)?.text.clone();
    let d = text.split("[default: ").nth(1)?.split(']').next()?;
    Some(d.split([' ', ';']).next()?.to_string())
}

/// A field of the default case's spec, as serialised.
fn spec_field(field: &str) -> serde_json::Value {
    let v = serde_json::to_value(ProblemSpec::default_case()).unwrap();
    v.get(field)
        .unwrap_or_else(|| panic!("no `{field}` in {v}"))
        .clone()
}

#[test]
fn the_defaults_the_problem_flags_state_are_the_specs() {
    use serde_json::json;
    let h = help(&["solve"]);
    // flag → the default the code uses: the default case's field, or the
    // constant a field falls back to when it is absent
    let table: Vec<(&str, serde_json::Value)> = vec![
        ("model", spec_field("model")["kind"].clone()),
        ("stiffness", json!(gaitopt::model::DEFAULT_STIFFNESS)),
        (
            "knee-regularization",
            json!(gaitopt::model::DEFAULT_KNEE_REGULARIZATION),
        ),
        ("cost", spec_field("cost")),
        ("beta", spec_field("beta")),
        ("g-constant", spec_field("g_constant")),
        (
            "swing-foot-mass",
            json!(gaitopt::spec::DEFAULT_SWING_FOOT_MASS),
        ),
        (
            "swing-exponent",
            json!(gaitopt::spec::DEFAULT_SWING_EXPONENT),
        ),
        ("curvature", spec_field("curvature")),
        ("fmax", spec_field("max_leg_force")),
        ("lmax", spec_field("max_leg_length")),
        ("structure", spec_field("structure")),
        ("intervals", spec_field("intervals")),
        ("starts", spec_field("starts")),
        ("seed", spec_field("seed")),
        ("smoothing", spec_field("smoothing")),
        ("b1", spec_field("b1")),
        ("b2", spec_field("b2")),
        ("min-stance-time", spec_field("min_stance_time")),
        ("max-iter", spec_field("max_iterations")),
        (
            "stride-min",
            json!(gaitopt::spec::DEFAULT_STRIDE_LENGTH_MIN),
        ),
        (
            "stride-max",
            json!(gaitopt::spec::DEFAULT_STRIDE_LENGTH_MAX),
        ),
        ("speed", spec_field("speed")),
        ("stride", spec_field("stride_length")),
        (
            "gravity-mps2",
            json!(gaitopt_sweep::reference::units::DEFAULT_GRAVITY_MPS2),
        ),
    ];
    for (flag, actual) in &table {
        let stated = stated_default(&h, flag)
            .unwrap_or_else(|| panic!("`solve --help` states no default for --{flag}"));
        let same = match (stated.parse::<f64>(), actual) {
            (Ok(x), v) if v.is_number() => (v.as_f64().unwrap() - x).abs() <= 1e-12 * x.abs(),
            (_, serde_json::Value::String(s)) => *s == stated,
            _ => false,
        };
        assert!(
            same,
            "--{flag}: the help says {stated}, the code uses {actual}"
        );
    }
    // "[default: none; 20 for springy models]"
    assert!(h.contains(&format!(
        "[default: none; {} for springy models]",
        gaitopt::spec::DEFAULT_SPRINGY_FORCE_RATE_MAX
    )));
    // every numeric default a problem or robot flag states is checked above
    for (f, l) in flags(&h) {
        if l.alias_of.is_some() {
            continue;
        }
        let numeric = stated_default(&h, &f).is_some_and(|d| d.parse::<f64>().is_ok());
        if numeric && !["threads", "linger"].contains(&f.as_str()) {
            assert!(
                table.iter().any(|(t, _)| *t == f),
                "--{f} states a default the test does not check: add it to the table"
            );
        }
    }
}

#[test]
fn the_top_level_help_says_what_the_units_are() {
    // clap wraps the text to the terminal's width: compare words
    let h = help(&[]).split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(!h.contains("All quantities are non-dimensional"), "{h}");
    for claim in ["√(g l)", "m g l", "--leg-length-m", "--body-mass-kg", "SI"] {
        assert!(h.contains(claim), "`gaitopt --help` lacks {claim}: {h}");
    }
}
