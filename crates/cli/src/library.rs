//! `gaitopt library build|show`: a gait library over speed for a robot,
//! built (and cached) from a speed range or read from a sweep directory,
//! printed as a table in m/s and non-dimensional units.

use super::problem::SpecArgs;
use super::robot::{stride_to_nondim, RobotArgs};
use super::summary::quantity::short;
use super::{EXIT_BAD_INPUT, EXIT_NO_GAIT};
use clap::{Args, Subcommand};
use gaitopt::search::SearchOptions;
use gaitopt::spec::{DEFAULT_STRIDE_LENGTH_MAX, DEFAULT_STRIDE_LENGTH_MIN};
use gaitopt_sweep::reference::cache::{read_cache_any, CacheStatus};
use gaitopt_sweep::reference::units::Robot;
use gaitopt_sweep::reference::{Library, LibraryError, StrideLaw};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// `gaitopt library`.
#[derive(Debug, Args)]
pub struct LibraryArgs {
    /// build or show.
    #[command(subcommand)]
    pub command: LibraryCommand,
}

/// `library` subcommands.
#[derive(Debug, Subcommand)]
pub enum LibraryCommand {
    /// Build a library (one optimisation per speed, in parallel; cached with
    /// --cache) or read it from a sweep directory, and print its table.
    #[command(allow_negative_numbers = true)]
    Build(Box<BuildArgs>),
    /// Print the table of a cached library or of a sweep directory.
    Show(ShowArgs),
}

/// `gaitopt library build`.
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// The problem flags, without speed and stride: the library sets them
    /// (`--speeds`/`--speeds-mps`, `--stride-law`/`--stride-m`).
    #[command(flatten)]
    pub problem: SpecArgs,
    /// The robot flags (SI units).
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Library speeds in m/s, `from:to:n` (n speeds, ends included) or
    /// `[v1, v2, …]`; needs a robot.
    #[arg(long, value_name = "FROM:TO:N", help_heading = "Library")]
    pub speeds_mps: Option<String>,
    /// Library speeds, non-dimensional V, `from:to:n` or `[v1, …]`.
    #[arg(long, value_name = "FROM:TO:N", help_heading = "Library")]
    pub speeds: Option<String>,
    /// Take the gaits from this `gaitopt sweep` output directory instead of
    /// solving (then no problem flags, speeds or cache).
    #[arg(long, value_name = "DIR", help_heading = "Library")]
    pub sweep: Option<PathBuf>,
    /// Stride law, non-dimensional: `power:C:E` (D = C V^E), `fixed:D`, or
    /// `optimal[:MIN:MAX]` (each speed's stride of least cost of transport,
    /// in [0.2, 4] by default; needs --swing-cost). [default: power:2.5:0.6]
    #[arg(long, value_name = "LAW", help_heading = "Library")]
    pub stride_law: Option<String>,
    /// A fixed stride in metres for every speed (needs a robot; instead of
    /// --stride-law).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "M",
        help_heading = "Library"
    )]
    pub stride_m: Option<f64>,
    /// Cache file: used when valid for exactly this problem, else (re)built
    /// and written. [default: no cache]
    #[arg(long, value_name = "FILE", help_heading = "Library")]
    pub cache: Option<PathBuf>,
    /// Worker threads, in [1, 256]. [default: all cores]
    #[arg(long, help_heading = "Library")]
    pub threads: Option<usize>,
    /// Print only the table, errors and warnings.
    #[arg(long, short, help_heading = "Library")]
    pub quiet: bool,
}

/// `gaitopt library show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// A library cache file.
    #[arg(long, value_name = "FILE", conflicts_with = "sweep")]
    pub cache: Option<PathBuf>,
    /// A `gaitopt sweep` output directory.
    #[arg(long, value_name = "DIR")]
    pub sweep: Option<PathBuf>,
    /// Stride law selecting one stride per speed of a 2-D sweep.
    #[arg(long, value_name = "LAW")]
    pub stride_law: Option<String>,
    /// Robot leg length, m (with --body-mass-kg: m/s, m, s columns).
    #[arg(long, allow_hyphen_values = true, value_name = "M")]
    pub leg_length_m: Option<f64>,
    /// Robot body mass, kg.
    #[arg(long, allow_hyphen_values = true, value_name = "KG")]
    pub body_mass_kg: Option<f64>,
    /// Gravity, m/s². [default: 9.81]
    #[arg(long, allow_hyphen_values = true, value_name = "MPS2")]
    pub gravity_mps2: Option<f64>,
}

/// Parse a stride law: `power:C:E` or `fixed:D` (non-dimensional).
pub fn parse_stride_law(s: &str) -> Result<StrideLaw, String> {
    let parts: Vec<&str> = s.trim().split(':').map(str::trim).collect();
    let num = |t: &str| {
        t.parse::<f64>()
            .map_err(|_| format!("invalid `stride_law` = `{s}`: `{t}` is not a number"))
    };
    let law = match parts.as_slice() {
        ["fixed", d] => StrideLaw::Fixed(num(d)?),
        ["power", c, e] => StrideLaw::Power {
            coefficient: num(c)?,
            exponent: num(e)?,
        },
        ["optimal"] => StrideLaw::Optimal {
            min: DEFAULT_STRIDE_LENGTH_MIN,
            max: DEFAULT_STRIDE_LENGTH_MAX,
        },
        ["optimal", lo, hi] => StrideLaw::Optimal {
            min: num(lo)?,
            max: num(hi)?,
        },
        _ => {
            return Err(format!(
                "invalid `stride_law` = `{s}`: must be `power:C:E` (D = C V^E), `fixed:D` or `optimal[:MIN:MAX]`"
            ))
        }
    };
    law.validate().map_err(|e| e.to_string())?;
    Ok(law)
}

/// A stride law for reading: `D = 2.5 V^0.6`, `D = 1.3` (not
/// 1.2999999999999998, as an SI stride converts).
fn law_text(law: StrideLaw) -> String {
    match law {
        StrideLaw::Fixed(d) => format!("D = {}", short(d)),
        StrideLaw::Power {
            coefficient,
            exponent,
        } => format!("D = {} V^{}", short(coefficient), short(exponent)),
        StrideLaw::Optimal { min, max } => {
            format!("D optimal in [{}, {}]", short(min), short(max))
        }
    }
}

/// The library table: speed (m/s with a robot, and V), gait class, stride
/// (m and D), period (s and T), cost of transport.
pub fn table(lib: &Library, robot: Option<&Robot>) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "library: {} biped, {} cost, {} gaits, V in [{}, {}]{}",
        lib.model,
        lib.cost_model,
        lib.len(),
        short(lib.speed_range().0),
        short(lib.speed_range().1),
        lib.stride_law
            .map(|l| format!(", stride law {}", law_text(l)))
            .unwrap_or_default()
    );
    match robot {
        Some(r) => {
            let _ = writeln!(
                o,
                "robot: l = {} m, m = {} kg, g = {} m/s²",
                short(r.leg_length_m),
                short(r.body_mass_kg),
                short(r.gravity_mps2)
            );
            let _ = writeln!(
                o,
                "{:>9} {:>8}  {:<13} {:>9} {:>7} {:>9} {:>7} {:>10}  structure",
                "v [m/s]", "V", "class", "stride[m]", "D", "T [s]", "T", "COT"
            );
        }
        None => {
            let _ = writeln!(
                o,
                "{:>8}  {:<13} {:>7} {:>7} {:>10}  structure",
                "V", "class", "D", "T", "COT"
            );
        }
    }
    for g in lib.gaits() {
        match robot {
            Some(r) => {
                let _ = writeln!(
                    o,
                    "{:>9.4} {:>8.4}  {:<13} {:>9.4} {:>7.4} {:>9.4} {:>7.4} {:>10.6}  {}",
                    g.speed * r.velocity_mps(),
                    g.speed,
                    g.gait_class.name(),
                    g.stride_length * r.length_m(),
                    g.stride_length,
                    g.period * r.time_s(),
                    g.period,
                    g.cost_of_transport,
                    g.structure
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "{:>8.4}  {:<13} {:>7.4} {:>7.4} {:>10.6}  {}",
                    g.speed,
                    g.gait_class.name(),
                    g.stride_length,
                    g.period,
                    g.cost_of_transport,
                    g.structure
                );
            }
        }
    }
    let _ = writeln!(
        o,
        "COT: metabolic cost per body weight and distance (dimensionless for the work cost); V, D, T non-dimensional"
    );
    for n in &lib.notes {
        let _ = writeln!(o, "note: {n}");
    }
    o
}

/// Run `gaitopt library`; returns the exit code.
pub fn run(args: LibraryArgs) -> i32 {
    match args.command {
        LibraryCommand::Build(a) => build(*a),
        LibraryCommand::Show(a) => show(a),
    }
}

fn exit_of(e: &LibraryError) -> i32 {
    if e.is_bad_input() {
        EXIT_BAD_INPUT
    } else {
        EXIT_NO_GAIT
    }
}

/// A bad flag of `library build`: its message (exit 2).
type Bad = String;

fn build(a: BuildArgs) -> i32 {
    let checked = check_build(&a);
    let (robot, law) = match checked {
        Ok(c) => c,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    // `--units nondim` prints the non-dimensional table even with a robot
    let shown = robot.filter(|r| a.robot.si_summary(Some(r)));
    let result = match &a.sweep {
        Some(dir) => Library::from_sweep_dir_with_law(dir, law),
        None => match solve_library(&a, robot.as_ref(), law) {
            Ok(r) => r,
            Err(e) => {
                errln!("error: {e}");
                return EXIT_BAD_INPUT;
            }
        },
    };
    match result {
        Ok(lib) => {
            out!("{}", table(&lib, shown.as_ref()));
            0
        }
        Err(e) => {
            errln!("error: {e}");
            exit_of(&e)
        }
    }
}

/// The flags that do not depend on the source: threads, the robot and the
/// stride law; with `--sweep`, that nothing asks for a solve.
fn check_build(a: &BuildArgs) -> Result<(Option<Robot>, Option<StrideLaw>), Bad> {
    if let Some(t) = a.threads.filter(|t| !(1..=256).contains(t)) {
        return Err(format!(
            "invalid `threads` = {t}: must be an integer in [1, 256]"
        ));
    }
    let robot = a.robot.robot().map_err(|e| e.to_string())?;
    let law = match (&a.stride_law, a.stride_m) {
        (Some(_), Some(_)) => {
            return Err("`--stride-law` and `--stride-m` both given: give the stride once".into())
        }
        (Some(s), None) => Some(parse_stride_law(s)?),
        (None, Some(d)) => Some(StrideLaw::Fixed(
            stride_to_nondim("stride_m", d, robot.as_ref()).map_err(|e| e.to_string())?,
        )),
        (None, None) => None,
    };
    if a.sweep.is_some() {
        if a.speeds.is_some() || a.speeds_mps.is_some() {
            return Err(
                "`--sweep` takes its speeds from the sweep; drop `--speeds`/`--speeds-mps`".into(),
            );
        }
        if a.cache.is_some() {
            return Err("`--cache` caches built libraries; a sweep directory is read as is".into());
        }
        let given = a.problem.given().map_err(|e| e.to_string())?;
        if !given.is_empty() {
            return Err(format!(
                "`--sweep` reads the sweep's gaits as they were solved: drop the problem flags ({})",
                given.join(", ")
            ));
        }
    }
    Ok((robot, law))
}

/// The speeds of `--speeds` or `--speeds-mps`, non-dimensional.
fn speeds_of(a: &BuildArgs, robot: Option<&Robot>) -> Result<Vec<f64>, Bad> {
    match (&a.speeds, &a.speeds_mps) {
        (Some(_), Some(_)) => {
            Err("`--speeds` and `--speeds-mps` both given: give the speeds once".into())
        }
        (None, None) => Err(
            "no speeds: give `--speeds-mps FROM:TO:N` (with a robot) or `--speeds FROM:TO:N`"
                .into(),
        ),
        (Some(s), None) => {
            gaitopt_sweep::grid::parse_values("speeds", s).map_err(|e| e.to_string())
        }
        (None, Some(s)) => {
            let Some(r) = robot else {
                return Err("`--speeds-mps` needs a robot: a speed in m/s becomes the model's V = v/√(g l) only for a leg length l; give --leg-length-m and --body-mass-kg".into());
            };
            let v =
                gaitopt_sweep::grid::parse_values("speeds_mps", s).map_err(|e| e.to_string())?;
            Ok(v.into_iter().map(|x| r.speed_to_nondim(x)).collect())
        }
    }
}

/// Solve the library (or load it from `--cache`): the outer error is a bad
/// flag, the inner one the build's.
fn solve_library(
    a: &BuildArgs,
    robot: Option<&Robot>,
    law: Option<StrideLaw>,
) -> Result<Result<Library, LibraryError>, Bad> {
    let (spec, warnings) = a
        .problem
        .to_spec_with_warnings()
        .map_err(|e| e.to_string())?;
    for w in warnings {
        errln!("warning: {w}");
    }
    let speeds = speeds_of(a, robot)?;
    let law = law.unwrap_or(StrideLaw::Power {
        coefficient: 2.5,
        exponent: 0.6,
    });
    Library::specs(&spec, &speeds, law).map_err(|e| e.to_string())?;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(speeds.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} speeds")
            .expect("static template"),
    );
    let progress = |done: usize, _total: usize| bar.set_position(done as u64);
    let opts = SearchOptions {
        threads: a.threads,
        ..SearchOptions::default()
    };
    let result = match &a.cache {
        Some(path) => Library::load_or_build_cached(path, &spec, &speeds, law, &opts, &progress)
            .map(|c| {
                for w in &c.warnings {
                    errln!("warning: {w}");
                }
                if !a.quiet {
                    let what = match c.status {
                        CacheStatus::Loaded => "loaded from",
                        CacheStatus::Built => "built and written to",
                        CacheStatus::Rebuilt { .. } => "rebuilt into",
                    };
                    errln!("library {what} {}", path.display());
                }
                c.library
            }),
        None => Library::build(&spec, &speeds, law, &opts, &progress),
    };
    bar.finish_and_clear();
    Ok(result)
}

fn show(a: ShowArgs) -> i32 {
    let robot = match (a.leg_length_m, a.body_mass_kg) {
        (Some(l), Some(m)) => match Robot::new(l, m, a.gravity_mps2.unwrap_or(9.81)) {
            Ok(r) => Some(r),
            Err(e) => {
                errln!("error: {e}");
                return EXIT_BAD_INPUT;
            }
        },
        (None, None) if a.gravity_mps2.is_none() => None,
        _ => {
            errln!("error: a robot needs both --leg-length-m and --body-mass-kg (and --gravity-mps2 only with them)");
            return EXIT_BAD_INPUT;
        }
    };
    let law = match a.stride_law.as_deref().map(parse_stride_law).transpose() {
        Ok(l) => l,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let lib = match (&a.cache, &a.sweep) {
        (Some(p), None) => {
            if law.is_some() {
                errln!("error: `--stride-law` selects from a 2-D sweep; a cache has its own");
                return EXIT_BAD_INPUT;
            }
            read_cache_any(p).map_err(|e| format!("library cache {}: {e}", p.display()))
        }
        (None, Some(d)) => Library::from_sweep_dir_with_law(d, law).map_err(|e| e.to_string()),
        _ => Err("give `--cache FILE` or `--sweep DIR`".to_string()),
    };
    match lib {
        Ok(lib) => {
            out!("{}", table(&lib, robot.as_ref()));
            0
        }
        Err(e) => {
            errln!("error: {e}");
            EXIT_BAD_INPUT
        }
    }
}
