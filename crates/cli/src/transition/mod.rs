//! `gaitopt transition`: the optimal strides from one periodic gait to
//! another ([`gaitopt::transition`]), with its summary and files.

mod page;

use super::problem::SpecArgs;
use super::{output, EXIT_BAD_INPUT, EXIT_NO_GAIT};
use clap::Args;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, Stride};
use gaitopt::transition::{solve_transition, Transition, TransitionProblem, MAX_STRIDES};
use serde_json::json;
use std::path::{Path, PathBuf};

/// `gaitopt transition`.
#[derive(Debug, Args)]
pub struct TransitionArgs {
    /// Model, cost, constraints and solver settings (as for `solve`; its
    /// speed and stride are the two gaits' below).
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Speed V of the gait left, √(g l).
    #[arg(long, allow_hyphen_values = true, help_heading = "Transition")]
    pub from_speed: f64,
    /// Its stride length D, leg lengths. [default: 2.5 V^0.6, the paper's
    /// human-like law]
    #[arg(long, allow_hyphen_values = true, help_heading = "Transition")]
    pub from_stride: Option<f64>,
    /// Speed V of the gait joined, √(g l).
    #[arg(long, allow_hyphen_values = true, help_heading = "Transition")]
    pub to_speed: f64,
    /// Its stride length D, leg lengths. [default: 2.5 V^0.6]
    #[arg(long, allow_hyphen_values = true, help_heading = "Transition")]
    pub to_stride: Option<f64>,
    /// Strides of the transition, 1–3.
    #[arg(long, default_value_t = 2, help_heading = "Transition")]
    pub strides: usize,
    /// Write transition.json, transition.csv and transition.html into this directory.
    #[arg(long, value_name = "DIR", help_heading = "Output")]
    pub out: Option<PathBuf>,
    /// Write the result as JSON: both gaits and the transition, non-dimensional.
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub json: Option<PathBuf>,
    /// Write the transition's sampled trajectories as CSV (non-dimensional;
    /// a `stride` column numbers its strides from 1).
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub csv: Option<PathBuf>,
    /// Write a self-contained HTML page: the summary and the motion and
    /// forces of the gait left, the transition and the gait joined.
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub html: Option<PathBuf>,
    /// Print nothing but errors and warnings.
    #[arg(long, short, help_heading = "Output")]
    pub quiet: bool,
}

/// What every number of the JSON is in.
const UNITS: &str = "non-dimensional: lengths in leg lengths l, times in √(l/g), speeds in \
√(g l), forces in body weights m g, work and cost in m g l";

/// The human-like stride law of the paper's fig. 5, D = 2.5 V^0.6.
fn human_stride(v: f64) -> f64 {
    2.5 * v.powf(0.6)
}

/// Run `gaitopt transition`; returns the exit code.
pub fn run(args: &TransitionArgs) -> i32 {
    let (base, from, to) = match prepare(args) {
        Ok(p) => p,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let mut gaits = Vec::new();
    for (name, spec) in [("from", &from), ("to", &to)] {
        match optimize(spec, &SearchOptions::default(), &|_| {}) {
            Ok(s) => gaits.push(s),
            Err(e) => {
                errln!(
                    "error: no `{name}` gait at V = {}, D = {}: {e}",
                    spec.speed,
                    spec.stride_length()
                );
                return EXIT_NO_GAIT;
            }
        }
    }
    let (a, b) = (&gaits[0], &gaits[1]);
    let problem = TransitionProblem {
        spec: &base,
        from: &a.seed,
        to: &b.seed,
        strides: args.strides,
        deadline: None,
        cancel: None,
    };
    let t = match solve_transition(&problem) {
        Ok(t) => t,
        Err(e) => {
            errln!("error: {e}");
            record_failure(args, &e.to_string(), &base);
            return if e.is_bad_input() {
                EXIT_BAD_INPUT
            } else {
                EXIT_NO_GAIT
            };
        }
    };
    if !args.quiet {
        out!("{}", summary(&t, a, b));
    }
    if let Err(e) = write_outputs(args, &t, a, b) {
        errln!("error: {e:#}");
        return EXIT_BAD_INPUT;
    }
    0
}

/// The base spec and the two gaits' specs, every flag checked.
fn prepare(args: &TransitionArgs) -> Result<(ProblemSpec, ProblemSpec, ProblemSpec), String> {
    let (base, warnings) = args
        .spec
        .to_spec_with_warnings()
        .map_err(|e| e.to_string())?;
    for w in warnings {
        errln!("warning: {w}");
    }
    gaitopt::transition::supported(&base).map_err(|e| e.to_string())?;
    if !(1..=MAX_STRIDES).contains(&args.strides) {
        return Err(format!(
            "invalid `strides` = {}: a transition has 1 to {MAX_STRIDES} strides",
            args.strides
        ));
    }
    let point = |flag: &str, v: f64, d: Option<f64>| -> Result<ProblemSpec, String> {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!(
                "invalid `{flag}-speed` = {v}: must be a finite number > 0"
            ));
        }
        let d = d.unwrap_or_else(|| human_stride(v));
        let mut s = base.clone();
        s.speed = v;
        s.stride = Stride::Fixed(d);
        s.validate().map_err(|e| {
            format!("the `{flag}` gait (--{flag}-speed {v}, --{flag}-stride {d}): {e}")
        })?;
        Ok(s)
    };
    let from = point("from", args.from_speed, args.from_stride)?;
    let to = point("to", args.to_speed, args.to_stride)?;
    Ok((base, from, to))
}

/// The printed summary: both gaits and the transition, with units.
fn summary(t: &Transition, a: &Solution, b: &Solution) -> String {
    let gait = |name: &str, s: &Solution| {
        format!(
            "{name}: {} ({}) at V = {:.4} √(gl), D = {:.4} l, T = {:.4} √(l/g): metabolic cost {:.6} m g l per stride, CoT {:.5}\n",
            s.gait.gait_class,
            s.gait.structure,
            s.speed,
            s.stride_length,
            s.period,
            s.gait.metabolic_cost,
            s.gait.cost_of_transport
        )
    };
    let mut out = gait("from", a);
    out += &gait("to  ", b);
    out += &format!(
        "transition: {} stride(s) of `{}`, {:.4} l in {:.4} √(l/g) ({}): metabolic cost {:.6} m g l, CoT {:.5}\n",
        t.strides,
        t.structure,
        t.distance,
        t.duration,
        t.cost_formulation,
        t.metabolic_cost,
        t.cost_of_transport
    );
    out += &format!(
        "  W+ {:.6}, W- {:.6} m g l; peak leg force {:.4} m g; ends off the gaits' states by {:.1e}; re-integrated defect {:.1e} l\n",
        t.positive_work, t.negative_work, t.peak_leg_force, t.boundary_error, t.resimulation.max_defect
    );
    out += &format!(
        "  solved in {} iterations, {:.3} s ({})\n",
        t.iterations, t.wall_time_s, t.solver_status
    );
    out
}

/// The JSON document of a transition and its two gaits.
fn document(t: &Transition, a: &Solution, b: &Solution) -> serde_json::Value {
    json!({
        "format": "gaitopt-transition",
        "format_version": 1,
        "units": UNITS,
        "from": a.gait,
        "to": b.gait,
        "transition": t,
    })
}

/// The stride (1..=N) each sample of `t` lies in: by its phases (each
/// stride has the same count).
fn stride_column(t: &Transition) -> Vec<f64> {
    let per = t.phases.len() / t.strides.max(1);
    let starts: Vec<f64> = (0..t.strides).map(|i| t.phases[i * per].start).collect();
    let ts = &t.samples.t;
    (0..ts.len())
        .map(|i| {
            // a boundary sample appears twice: the first copy ends the stride
            // before, the second opens the next
            let right = i > 0 && ts[i - 1] == ts[i];
            let n = starts
                .iter()
                .filter(|&&s| s < ts[i] || (right && s == ts[i]))
                .count();
            n.max(1) as f64
        })
        .collect()
}

/// Write every file asked for, saying so unless `--quiet`.
fn write_outputs(
    args: &TransitionArgs,
    t: &Transition,
    a: &Solution,
    b: &Solution,
) -> anyhow::Result<()> {
    let dir = args.out.as_deref();
    let pick =
        |flag: &Option<PathBuf>, name: &str| flag.clone().or_else(|| dir.map(|d| d.join(name)));
    let wrote = |p: &Path| {
        if !args.quiet {
            outln!("wrote {}", p.display());
        }
    };
    if let Some(p) = pick(&args.json, "transition.json") {
        output::write_value(&document(t, a, b), &p)?;
        wrote(&p);
    }
    if let Some(p) = pick(&args.csv, "transition.csv") {
        output::write_samples_csv(&t.samples, &[("stride", stride_column(t))], &p)?;
        wrote(&p);
    }
    if let Some(p) = pick(&args.html, "transition.html") {
        let html = page::page(t, a, b)?;
        if let Some(d) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d)?;
        }
        std::fs::write(&p, html)?;
        wrote(&p);
    }
    Ok(())
}

/// Record a failed transition where its JSON would have gone.
fn record_failure(args: &TransitionArgs, message: &str, spec: &ProblemSpec) {
    let path = args
        .json
        .clone()
        .or_else(|| args.out.as_ref().map(|d| d.join("transition.json")));
    if let Some(p) = path {
        let doc = json!({"status": "failed", "message": message, "spec": spec});
        if let Err(e) = output::write_value(&doc, &p) {
            errln!("error: {e:#}");
        }
    }
}
