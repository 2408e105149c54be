//! `gaitopt view`: a gait JSON → one self-contained HTML viewer page.
//! A directory must be a sweep (its phase map is future work: the seam is
//! [`crate::viewer::Input::Sweep`]). Bad input exits 2 with a message.

use crate::viewer::{self, Input, ViewError};
use clap::Args;
use std::path::{Path, PathBuf};

/// `gaitopt view` flags.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A gait JSON (from `gaitopt solve --json` or `--out`, or `reproduce`).
    #[arg(value_name = "GAIT.json")]
    pub input: PathBuf,
    /// The HTML page to write. [default: the input with extension .html]
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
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
    let html = match viewer::classify(&args.input) {
        Ok(Input::Gait(p)) => viewer::page_from_file(&p),
        Ok(Input::Sweep(p)) => Err(ViewError::SweepUnsupported(p)),
        Err(e) => Err(e),
    };
    let html = match html {
        Ok(h) => h,
        Err(e) => {
            eprintln!("error: {e}");
            return super::EXIT_BAD_INPUT;
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.input.with_extension("html"));
    if out == args.input {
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
