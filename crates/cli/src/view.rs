//! `gaitopt view`: a gait JSON → one self-contained HTML viewer page; a
//! sweep directory → its map page (phase diagram or COT curves, hover and
//! click) plus one viewer page per point. Bad input exits 2 with a message.

use crate::viewer::{self, Input};
use clap::Args;
use std::path::{Path, PathBuf};

/// `gaitopt view` flags.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A gait JSON (from `gaitopt solve --json` or `--out`, or `reproduce`),
    /// or a sweep directory (from `gaitopt sweep --out DIR`).
    #[arg(value_name = "GAIT.json|SWEEP_DIR")]
    pub input: PathBuf,
    /// The HTML page to write. [default: the gait JSON with extension .html;
    /// for a sweep, DIR/map.html, with the point pages in DIR/map-points/]
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print nothing but errors (and, for a sweep, warnings).
    #[arg(long, short)]
    pub quiet: bool,
}

/// Write a viewer page, creating the parent directory.
pub fn write_page(html: &str, path: &Path) -> anyhow::Result<()> {
    use anyhow::Context;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating directory {}", dir.display()))?;
    }
    std::fs::write(path, html).with_context(|| format!("writing {}", path.display()))
}

/// Run the command; returns the exit code.
pub fn run(args: ViewArgs) -> i32 {
    match viewer::classify(&args.input) {
        Ok(Input::Gait(p)) => run_gait(&args, &p),
        Ok(Input::Sweep(p)) => run_sweep(&args, &p),
        Err(e) => {
            eprintln!("error: {e}");
            super::EXIT_BAD_INPUT
        }
    }
}

fn run_gait(args: &ViewArgs, input: &Path) -> i32 {
    let html = match viewer::page_from_file(input) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("error: {e}");
            return super::EXIT_BAD_INPUT;
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| input.with_extension("html"));
    if out == input {
        eprintln!(
            "error: the output {} would overwrite the input; pass -o FILE.html",
            out.display()
        );
        return super::EXIT_BAD_INPUT;
    }
    match write_page(&html, &out) {
        Ok(()) => {
            if !args.quiet {
                println!("wrote {} ({} kB)", out.display(), html.len().div_ceil(1000));
            }
            0
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            super::EXIT_BAD_INPUT
        }
    }
}

/// The map page and the directory of its point pages (beside the map,
/// named after it: `map.html` → `map-points/`).
fn sweep_outputs(args: &ViewArgs, dir: &Path) -> (PathBuf, PathBuf) {
    let out = args.out.clone().unwrap_or_else(|| dir.join("map.html"));
    let stem = out
        .file_stem()
        .map_or("map".into(), |s| s.to_string_lossy().into_owned());
    (out, PathBuf::from(format!("{stem}-points")))
}

fn run_sweep(args: &ViewArgs, dir: &Path) -> i32 {
    let (out, points_rel) = sweep_outputs(args, dir);
    if out.is_dir() {
        eprintln!(
            "error: the output {} is a directory; pass -o FILE.html",
            out.display()
        );
        return super::EXIT_BAD_INPUT;
    }
    let pages = match viewer::sweep::sweep_pages(dir, &points_rel) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return super::EXIT_BAD_INPUT;
        }
    };
    for w in &pages.warnings {
        eprintln!("warning: {w}");
    }
    let base = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    // stale pages of an earlier run (a point that has since failed) must
    // not linger: the directory is ours, named after the map
    let points_dir = base.join(&points_rel);
    if points_dir.is_dir() {
        if let Err(e) = std::fs::remove_dir_all(&points_dir) {
            eprintln!("error: removing {}: {e}", points_dir.display());
            return super::EXIT_BAD_INPUT;
        }
    }
    for (rel, html) in &pages.points {
        if let Err(e) = write_page(html, &base.join(rel)) {
            eprintln!("error: {e:#}");
            return super::EXIT_BAD_INPUT;
        }
    }
    match write_page(&pages.map, &out) {
        Ok(()) => {
            if !args.quiet {
                println!(
                    "wrote {} ({} kB) and {} point pages in {}",
                    out.display(),
                    pages.map.len().div_ceil(1000),
                    pages.points.len(),
                    points_dir.display()
                );
            }
            0
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            super::EXIT_BAD_INPUT
        }
    }
}
