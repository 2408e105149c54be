//! `gaitopt reproduce`: solve the paper's figure presets in parallel and put
//! each paper claim beside what gaitopt measured, with its verdict
//! ([`claims`]).

pub mod claims;

use super::output;
use crate::viewer::{GalleryEntry, Measured};
use anyhow::{bail, Context, Result};
use clap::Args;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `gaitopt reproduce` flags.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Figures to reproduce, by preset name or figure label (e.g. `fig09a`, `9a`, `14`).
    #[arg(value_name = "FIG")]
    pub figures: Vec<String>,
    /// Reproduce every preset.
    #[arg(long)]
    pub all: bool,
    /// Output directory: a JSON, an SVG and an HTML viewer page per case,
    /// summary.md and the index.html gallery.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Directory of the presets. [default: config/cases, else the source
    /// tree's config/cases]
    #[arg(long, value_name = "DIR")]
    pub cases: Option<PathBuf>,
    /// Override every preset's intervals per single stance.
    #[arg(long)]
    pub intervals: Option<usize>,
    /// Override every preset's cold starts per structure.
    #[arg(long)]
    pub starts: Option<usize>,
    /// Print nothing but errors and the paths of summary.md and index.html.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A loaded preset.
#[derive(Debug, Clone)]
pub struct Case {
    /// File stem, e.g. `fig09a_force_rate`.
    pub name: String,
    /// The spec.
    pub spec: ProblemSpec,
}

/// Load every `*.toml` preset of `dir`, sorted by name.
pub fn load_cases(dir: &Path) -> Result<Vec<Case>> {
    let mut cases = Vec::new();
    let entries = std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))?;
    for e in entries {
        let p = e?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let spec = ProblemSpec::from_toml_file(&p)?;
            spec.validate()
                .with_context(|| format!("preset {}", p.display()))?;
            let name = p
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string();
            cases.push(Case { name, spec });
        }
    }
    cases.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(cases)
}

/// Whether `sel` names `case` (its name, its prefix before `_`, or its figure).
fn matches(case: &Case, sel: &str) -> bool {
    let sel = sel.trim().to_ascii_lowercase();
    let short = case.name.split('_').next().unwrap_or("");
    let fig = case
        .spec
        .meta
        .as_ref()
        .map(|m| m.figure.to_ascii_lowercase())
        .unwrap_or_default();
    let sel_num = sel
        .trim_start_matches("fig")
        .trim_start_matches('0')
        .to_string();
    case.name == sel
        || short == sel
        || short.trim_start_matches("fig").trim_start_matches('0') == sel_num
        || fig == sel_num
        || fig.split(['-', ',']).next() == Some(sel_num.as_str())
}

fn default_cases_dir() -> PathBuf {
    let local = PathBuf::from("config/cases");
    if local.is_dir() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/cases")
    }
}

/// One row of the summary.
fn summary_row(case: &Case, r: &Result<Solution, String>, secs: f64) -> String {
    let meta = case.spec.meta.clone().unwrap_or_default();
    let claim = meta.claim.replace('|', "/");
    match r {
        Ok(s) => {
            let g = &s.gait;
            let active: Vec<String> = g
                .active_constraints
                .iter()
                .filter(|a| a.active_fraction > 0.05)
                .map(|a| format!("{} {:.0} %", a.name, 100.0 * a.active_fraction))
                .collect();
            let verdict = claims::verdict(&case.name, &case.spec, g)
                .map_or("-".to_string(), |v| v.line().replace('|', "/"));
            format!(
                "| {} | {} | {} | {} | {} ({}) | {:.5} | {:.5} | {:.1} | {:.1} | {:.3} | {} ({:.1} %) | {:.2e}{} | {} | {} | {:.1} |",
                case.name,
                meta.figure,
                claim,
                verdict,
                g.structure,
                g.gait_class,
                g.positive_work,
                g.leg_positive_work,
                100.0 * g.double_support_fraction,
                100.0 * g.flight_fraction,
                g.peak_leg_force,
                if g.symmetric { "yes" } else { "no" },
                100.0 * g.symmetry_error,
                g.positive_work + g.negative_work,
                if g.work_free { " (work-free)" } else { "" },
                if active.is_empty() { "-".to_string() } else { active.join(", ") },
                s.status,
                secs
            )
        }
        Err(e) => format!(
            "| {} | {} | {} | no gait | - | - | - | - | - | - | - | - | - | {} | {:.1} |",
            case.name,
            meta.figure,
            claim,
            e.replace('|', "/"),
            secs
        ),
    }
}

/// The gallery card of one case.
fn gallery_entry(case: &Case, r: &Result<Solution, String>, secs: f64) -> GalleryEntry {
    let meta = case.spec.meta.clone().unwrap_or_default();
    GalleryEntry {
        name: case.name.clone(),
        figure: meta.figure,
        claim: meta.claim,
        page: r.as_ref().ok().map(|_| format!("{}.html", case.name)),
        json: format!("{}.json", case.name),
        status: match r {
            Ok(s) => s.status.to_string(),
            Err(e) => e.clone(),
        },
        time_s: secs,
        measured: r.as_ref().ok().map(|s| {
            let mut m = Measured::of(s);
            m.claim_verdict = claims::verdict(&case.name, &case.spec, &s.gait).map(|v| v.line());
            m
        }),
    }
}

const TABLE_HEADER: &str = "| case | fig. | paper's claim | verdict | structure (class) | W⁺ [m g l] | leg W⁺ [m g l] | double support % | flight % | peak force [m g] | symmetric | muscle work [m g l] | active constraints | status | time [s] |";

/// The (case, row) pairs of the table of a summary.md.
fn old_rows(md: &str) -> Vec<(String, String)> {
    md.lines()
        .filter(|l| l.starts_with("| ") && *l != TABLE_HEADER)
        .filter_map(|l| {
            let name = l.split('|').nth(1)?.trim();
            // an older summary's header (other columns) is not a row
            (!name.is_empty() && name != "case").then(|| (name.to_string(), l.to_string()))
        })
        .collect()
}

/// Run the command; returns the exit code.
pub fn run(args: ReproduceArgs) -> i32 {
    match run_inner(&args) {
        Ok(code) => code,
        Err(e) => {
            errln!("error: {e:#}");
            super::EXIT_BAD_INPUT
        }
    }
}

fn run_inner(args: &ReproduceArgs) -> Result<i32> {
    let dir = args.cases.clone().unwrap_or_else(default_cases_dir);
    let all = load_cases(&dir)?;
    let selected: Vec<Case> = if args.all {
        all
    } else {
        if args.figures.is_empty() {
            bail!("name figures to reproduce (e.g. `fig04a 9a 14`) or pass --all");
        }
        let mut out = Vec::new();
        for sel in &args.figures {
            let hits: Vec<&Case> = all.iter().filter(|c| matches(c, sel)).collect();
            if hits.is_empty() {
                let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                bail!("no preset matches `{sel}`; presets: {}", names.join(", "));
            }
            for h in hits {
                if !out.iter().any(|c: &Case| c.name == h.name) {
                    out.push(h.clone());
                }
            }
        }
        out
    };
    let mut cases = selected;
    for c in cases.iter_mut() {
        if let Some(n) = args.intervals {
            c.spec.solver.intervals = n;
        }
        if let Some(k) = args.starts {
            c.spec.solver.starts = k;
        }
        c.spec.validate()?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(cases.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} cases {msg}",
        )
        .expect("static template"),
    );
    let t0 = Instant::now();
    let results: Vec<(Result<Solution, String>, f64)> = cases
        .par_iter()
        .map(|c| {
            let t = Instant::now();
            let r =
                optimize(&c.spec, &SearchOptions::default(), &|_| {}).map_err(|e| e.to_string());
            let secs = t.elapsed().as_secs_f64();
            if let Ok(s) = &r {
                let title = format!(
                    "{} (fig. {})",
                    c.name,
                    c.spec
                        .meta
                        .as_ref()
                        .map(|m| m.figure.as_str())
                        .unwrap_or("")
                );
                let json = args.out.join(format!("{}.json", c.name));
                let svg = args.out.join(format!("{}.svg", c.name));
                let html = args.out.join(format!("{}.html", c.name));
                if let Err(e) = output::write_json(s, &json)
                    .and_then(|_| output::write_plot(s, &title, &svg))
                    .and_then(|_| crate::viewer::page_from_solution(s))
                    .and_then(|h| super::view::write_page(&h, &html))
                {
                    bar.suspend(|| errln!("error: {}: {e:#}", c.name));
                }
            } else if let Err(e) = &r {
                let json = args.out.join(format!("{}.json", c.name));
                let doc = serde_json::json!({"status": "failed", "message": e, "spec": c.spec});
                let _ = output::write_value(&doc, &json);
            }
            bar.inc(1);
            bar.set_message(c.name.clone());
            (r, secs)
        })
        .collect();
    bar.finish_and_clear();
    let total = t0.elapsed().as_secs_f64();
    let path = args.out.join("summary.md");
    let mut failed = 0;
    let mut rows: Vec<(String, String)> = Vec::new();
    for (c, (r, secs)) in cases.iter().zip(&results) {
        failed += r.is_err() as usize;
        rows.push((c.name.clone(), summary_row(c, r, *secs)));
    }
    // A selection updates its rows of an existing summary.md and keeps the
    // others (e.g. of an earlier `--all`); `--all` writes it afresh.
    let mut note = String::new();
    if !args.all {
        if let Ok(old) = std::fs::read_to_string(&path) {
            let kept = old_rows(&old)
                .into_iter()
                .filter(|(name, _)| !rows.iter().any(|(n, _)| n == name))
                .collect::<Vec<_>>();
            if !kept.is_empty() {
                note = format!(
                    " This run solved {}; the {} other rows are kept from earlier runs.",
                    rows.iter()
                        .map(|(n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    kept.len()
                );
            }
            rows.extend(kept);
            rows.sort_by(|a, b| a.0.cmp(&b.0));
        }
    }
    let mut md = String::new();
    let _ = writeln!(md, "# gaitopt reproduce: Srinivasan (2011) figure cases\n");
    let _ = writeln!(
        md,
        "{} cases in {:.1} s on {} threads.{note} The verdict checks each claim in numbers (`claims.rs`; \"claim differs\" names the check that fails and what was measured). W⁺ is the muscle's positive work per stride, leg W⁺ the legs' (they differ only with springs); muscle work is W⁺ + W⁻; all in m g l, forces in body weights m g. Active constraints bind on more than 5 % of stance nodes.\n",
        cases.len(),
        total,
        rayon::current_num_threads()
    );
    let _ = writeln!(md, "{TABLE_HEADER}");
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (_, row) in &rows {
        let _ = writeln!(md, "{row}");
    }
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    let index = args.out.join("index.html");
    let entries: Vec<GalleryEntry> = cases
        .iter()
        .zip(&results)
        .map(|(c, (r, secs))| gallery_entry(c, r, *secs))
        .collect();
    let html = crate::viewer::gallery_page(
        "gaitopt reproduce: Srinivasan (2011) figure cases",
        &entries,
    )?;
    std::fs::write(&index, html).with_context(|| format!("writing {}", index.display()))?;
    if !args.quiet {
        outln!("{} cases in {:.1} s, {} failed", cases.len(), total, failed);
    }
    outln!("wrote {}", path.display());
    outln!("wrote {}", index.display());
    Ok(if failed > 0 { super::EXIT_NO_GAIT } else { 0 })
}
