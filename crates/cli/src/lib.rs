//! The `gaitopt` command line.

/// `outln!` that never panics: a full or closed stdout is ignored.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}
/// `print!` that never panics.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut o = std::io::stdout();
        let _ = write!(o, $($t)*);
        let _ = o.flush();
    }};
}
/// `errln!` that never panics: a full or closed stderr is ignored (the
/// exit code still tells).
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

pub mod bench;
pub mod bench_jitter;
pub mod bench_resolve;
pub mod bench_sweep;
pub mod library;
pub mod output;
pub mod problem;
pub mod reproduce;
pub mod robot;
pub mod shm;
pub mod solve;
pub mod summary;
pub mod sweep;
pub mod transition;
pub mod view;
pub mod viewer;

use clap::{Parser, Subcommand};
pub use problem::{PointArgs, ProblemArgs, SpecArgs};
pub use solve::SolveArgs;
pub use summary::summary;

/// Exit code for a bad flag, config file or spec value.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code when no gait was found (infeasible, or no start converged).
pub const EXIT_NO_GAIT: i32 = 1;

/// Energy-optimal gaits of simple biped models (Srinivasan 2011).
///
/// The model is non-dimensional, with leg length l, body mass m and gravity
/// g all equal to one. Problem flags (--speed, --stride, --fmax, …) and
/// printed values are in these units: speeds in √(g l), lengths in leg
/// lengths l, times in √(l/g), forces in body weights m g, work and cost per
/// stride in m g l.
///
/// A robot (--leg-length-m and --body-mass-kg, for `solve` and `library
/// build`) switches what is printed to SI (m, s, m/s, N, J, N·m) and accepts
/// SI flags (--speed-mps, --stride-m, --speeds-mps); the JSON and CSV keep
/// the non-dimensional values and gain SI copies beside them.
#[derive(Debug, Parser)]
#[command(name = "gaitopt", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Find the energy-optimal periodic gait for one speed and stride length
    /// (or the best stride, with --stride free) and print a summary.
    #[command(allow_negative_numbers = true)]
    Solve(Box<SolveArgs>),
    /// Benchmark the standard cases (listed in `bench --help`).
    #[command(about = bench::about(), long_about = bench::long_about())]
    Bench(bench::BenchArgs),
    /// Reproduce the paper's figure cases (config/cases) in parallel: a JSON,
    /// SVG and HTML viewer page per case, a summary.md of each claim beside
    /// the measured numbers, and an index.html gallery.
    Reproduce(reproduce::ReproduceArgs),
    /// Write a self-contained HTML page that animates a gait JSON, with linked
    /// plots, or the map page of a sweep directory with one page per point
    /// (no network; opens from file://).
    View(view::ViewArgs),
    /// Solve a grid of points over numeric spec fields (speed, stride_length,
    /// stiffness, …) for several structures: points.csv/.parquet, gaits/,
    /// resumable, shardable; `sweep merge` joins shards, `sweep plot`
    /// redraws the plots.
    Sweep(Box<sweep::SweepArgs>),
    /// Gait libraries over speed for a robot: `build` (solved, optionally
    /// cached, or read from a sweep) and `show`.
    Library(Box<library::LibraryArgs>),
    /// Solve the optimal transition of 1–3 strides from one periodic gait
    /// to another (a speed change, or walk → run): both gaits, then the
    /// strides between them, dynamically consistent; JSON, CSV and HTML.
    #[command(allow_negative_numbers = true)]
    Transition(Box<transition::TransitionArgs>),
}

/// Run the CLI; returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Solve(a) => solve::run(&a),
        Command::Bench(a) => bench::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::View(a) => view::run(a),
        Command::Sweep(a) => sweep::run(*a),
        Command::Library(a) => library::run(*a),
        Command::Transition(a) => transition::run(&a),
    }
}
