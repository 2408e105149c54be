//! `gaitopt bench sweep`: the continuation benchmark. A 12 × 10
//! (V, D) map of the springless telescoping biped under the work cost C_w,
//! the three structures of `auto`, run twice in one process: continuation
//! (warm starts plus cold safety nets), then cold starts only. Prints wall
//! time and points/s of both, the speedup, the share of points whose
//! winning gait class agrees, the largest relative cost difference of the
//! points where it agrees, and every point where one run's winner ranks
//! above the other's as the search ranks optima (by more than 0.1 % in
//! ranked cost: the cost, plus the work's resimulation error of an
//! unresolved optimum), whatever their classes (both are local optima: the
//! better one is the better answer, whichever run found it).

use clap::Args;
use gaitopt::search::{SearchOptions, SAME_OPTIMUM_TOLERANCE};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::grid::{Axis, Grid};
use gaitopt_sweep::journal::{self, Record};
use gaitopt_sweep::order::Shard;
use gaitopt_sweep::point::Continuation;
use gaitopt_sweep::{self as sweep, Plan};

/// `gaitopt bench sweep` flags.
#[derive(Debug, Args)]
pub struct BenchSweepArgs {
    /// Collocation intervals per single-stance phase, in [4, 2000].
    #[arg(long, default_value_t = 60)]
    pub intervals: usize,
    /// Cold starts per structure (the physical families first).
    #[arg(long, default_value_t = 3)]
    pub starts: usize,
    /// Speeds V: `a:b:n` (linear, ends included), `log:a:b:n` or `[v1,v2,…]`.
    #[arg(long, default_value = "0.15:1.25:12")]
    pub speed: String,
    /// Stride lengths D, as for --speed.
    #[arg(long, default_value = "0.3:3.0:10")]
    pub stride_length: String,
    /// Points per continuation block (the first of each is cold).
    #[arg(long, default_value_t = Continuation::default().block)]
    pub block: usize,
    /// A cold safety net every this many points of a block.
    #[arg(long, default_value_t = Continuation::default().net_every)]
    pub net_every: usize,
    /// Warm starts from the plain neighbour seed only (no secant predictor).
    #[arg(long)]
    pub no_predictor: bool,
    /// Keep the two sweep directories here (default: a temporary directory,
    /// removed at the end).
    #[arg(long, value_name = "DIR")]
    pub keep: Option<std::path::PathBuf>,
    /// Work-cost smoothing ε, in [0, 1]; 0 (the default) solves the exact
    /// work cost, 0.01 the paper's smoothed one.
    #[arg(long, default_value_t = 0.0)]
    pub smoothing: f64,
}

/// One run's records by linear index, its wall time and the process's CPU
/// time during it.
struct RunResult {
    records: Vec<Record>,
    wall_s: f64,
    cpu_s: Option<f64>,
}

/// CPU time (user + system, all threads) of this process so far, from
/// `/proc/self/stat` (Linux; `None` elsewhere). Unlike wall time it is
/// nearly independent of other load on the machine: the two runs of the
/// benchmark are compared on both.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the parenthesised command name; utime and stime are
    // fields 14 and 15 of proc(5), in clock ticks (USER_HZ = 100 on Linux)
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

fn run_once(plan: &Plan, dir: &std::path::Path) -> Result<RunResult, String> {
    let _ = std::fs::remove_dir_all(dir);
    let opts = SearchOptions::default();
    let cpu0 = process_cpu_s();
    let s = sweep::run(plan, dir, false, &opts, &|_, _| {}, &|_| {}).map_err(|e| e.to_string())?;
    let mut records = journal::read(&dir.join(journal::JOURNAL)).map_err(|e| format!("{e:#}"))?;
    records.sort_by_key(|r| r.linear);
    Ok(RunResult {
        records,
        wall_s: s.wall_time_s,
        cpu_s: cpu0.zip(process_cpu_s()).map(|(a, b)| b - a),
    })
}

/// A point's winner, as the comparison needs it.
struct Winner<'a> {
    class: &'a str,
    cost: f64,
    warm: bool,
    /// Whether its collocation resolves its work (a journal without the
    /// field counts as resolved).
    resolved: bool,
    /// The cost the search ranks it by (`cost` in a journal without it).
    ranked: f64,
}

impl Winner<'_> {
    /// `class cost`, with `(unresolved)` where it is.
    fn describe(&self) -> String {
        let note = if self.resolved { "" } else { " (unresolved)" };
        format!("{} {:.6}{note}", self.class, self.cost)
    }
}

/// The winner of a point.
fn winner(r: &Record) -> Option<Winner<'_>> {
    let w = r.rows.iter().find(|w| w.winner)?;
    Some(Winner {
        class: w.gait_class.as_deref()?,
        cost: w.cost?,
        warm: w.warm,
        resolved: w.resolved.unwrap_or(true),
        ranked: w.ranked_cost.or(w.cost)?,
    })
}

fn axis(field: &str, spec: &str) -> Result<Axis, String> {
    gaitopt_sweep::grid::parse_flag(&format!("{field}={spec}")).map_err(|e| e.to_string())
}

/// Run the benchmark; returns the exit code.
pub fn run(a: BenchSweepArgs) -> i32 {
    let mut plan = match plan_of(&a) {
        Ok(p) => p,
        Err(e) => {
            errln!("error: {e}");
            return super::EXIT_BAD_INPUT;
        }
    };
    let tmp = a.keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("gaitopt-bench-sweep-{}", std::process::id()))
    });
    let n = plan.grid.len();
    outln!(
        "{n} points ({}), {} structures, {} intervals, {} cold starts; continuation: block {}, net every {}, predictor {}",
        plan.grid
            .axes
            .iter()
            .map(|x| format!("{} {}", x.field, x.values.len()))
            .collect::<Vec<_>>()
            .join(" × "),
        plan.structures.len(),
        a.intervals,
        a.starts,
        a.block,
        a.net_every,
        if a.no_predictor { "off" } else { "on" }
    );
    let cont = match run_once(&plan, &tmp.join("continuation")) {
        Ok(r) => r,
        Err(e) => {
            errln!("error: continuation sweep: {e}");
            return super::EXIT_NO_GAIT;
        }
    };
    plan.continuation = Continuation::COLD;
    let cold = match run_once(&plan, &tmp.join("cold")) {
        Ok(r) => r,
        Err(e) => {
            errln!("error: cold sweep: {e}");
            return super::EXIT_NO_GAIT;
        }
    };
    if a.keep.is_none() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    let c = Comparison::of(&cont.records, &cold.records);
    print_comparison(&c, &cont, &cold, n, a.smoothing);
    print_breakdown(&cont.records);
    for d in &c.higher {
        outln!("  continuation worse at {d}");
    }
    for d in &c.lower {
        outln!("  cold worse at {d}");
    }
    for d in &c.disagreements {
        outln!("  differs at {d}");
    }
    0
}

/// The sweep the flags describe: the grid over V and D of the springless
/// telescoping biped, `auto`'s structures, with continuation.
fn plan_of(a: &BenchSweepArgs) -> Result<Plan, String> {
    if !(4..=gaitopt::spec::MAX_INTERVALS).contains(&a.intervals)
        || a.starts == 0
        || a.block == 0
        || a.net_every == 0
    {
        return Err(
            "--intervals must be in [4, 2000]; --starts, --block and --net-every at least 1".into(),
        );
    }
    if !(0.0..=1.0).contains(&a.smoothing) {
        return Err(format!(
            "invalid `smoothing` = {}: must be a finite number in [0, 1]",
            a.smoothing
        ));
    }
    let axes = vec![
        axis("speed", &a.speed)?,
        axis("stride_length", &a.stride_length)?,
    ];
    let mut base = ProblemSpec::new(1.0, 1.0);
    base.solver.intervals = a.intervals;
    base.solver.starts = a.starts;
    base.cost.smoothing = a.smoothing;
    let structures = base.structures();
    Ok(Plan {
        base,
        grid: Grid { axes },
        structures,
        shard: Shard::WHOLE,
        continuation: Continuation {
            enabled: true,
            block: a.block,
            net_every: a.net_every,
            predictor: !a.no_predictor,
        },
    })
}

/// The two runs point by point.
#[derive(Default)]
struct Comparison {
    /// Points where both runs found a gait.
    both: usize,
    /// Of those, points whose winning class agrees.
    agree: usize,
    /// Points whose continuation winner came from a warm start.
    warm_wins: usize,
    /// The largest relative cost difference where the classes agree, and where.
    max_rel: f64,
    worst: String,
    /// Where continuation's winner ranks above (`lower`) or below
    /// (`higher`) cold's by more than [`SAME_OPTIMUM_TOLERANCE`] in ranked
    /// cost, any class.
    lower: Vec<String>,
    higher: Vec<String>,
    /// Points whose classes differ, or where one run found no gait.
    disagreements: Vec<String>,
}

impl Comparison {
    fn of(cont: &[Record], cold: &[Record]) -> Self {
        let mut c = Comparison::default();
        for (w, k) in cont.iter().zip(cold) {
            match (winner(w), winner(k)) {
                (Some(a), Some(b)) => {
                    c.both += 1;
                    c.warm_wins += a.warm as usize;
                    if a.class == b.class {
                        c.agree += 1;
                        c.same_class(w, a.cost, b.cost);
                    } else {
                        c.disagreements.push(format!(
                            "{:?}: continuation {}, cold {}",
                            w.values,
                            a.describe(),
                            b.describe()
                        ));
                    }
                    c.rank(w, &a, &b);
                }
                (x, y) => c.disagreements.push(format!(
                    "{:?}: continuation {}, cold {}",
                    w.values,
                    x.map_or("no gait", |x| x.class),
                    y.map_or("no gait", |y| y.class)
                )),
            }
        }
        c
    }

    /// Where the classes agree, the largest relative cost difference.
    fn same_class(&mut self, w: &Record, cw: f64, cc: f64) {
        let rel = ((cw - cc) / cc.abs().max(1e-12)).abs();
        if rel > self.max_rel {
            self.max_rel = rel;
            self.worst = format!("{:?}: {cw:.6} vs {cc:.6}", w.values);
        }
    }

    /// Which run's winner is the better answer, as the search ranks optima
    /// (by ranked cost: an unresolved one's cost plus its work's
    /// resimulation error): both are local optima, so neither is the ground
    /// truth, and a cost difference is reported with its sign
    /// (continuation − cold, relative to cold).
    fn rank(&mut self, w: &Record, a: &Winner, b: &Winner) {
        let signed = (a.cost - b.cost) / b.cost.abs().max(1e-12);
        let by_rank = (a.ranked - b.ranked) / b.ranked.abs().max(1e-12);
        if by_rank.abs() <= SAME_OPTIMUM_TOLERANCE {
            return;
        }
        let worse = by_rank > 0.0;
        let at = format!(
            "{:?}: continuation {}, cold {} (ranked cost {:+.2} %, cost {:+.2} %)",
            w.values,
            a.describe(),
            b.describe(),
            100.0 * by_rank,
            100.0 * signed
        );
        if worse {
            self.higher.push(at);
        } else {
            self.lower.push(at);
        }
    }
}

/// Times, speedup and agreement of the two runs over `n` points.
fn print_comparison(c: &Comparison, cont: &RunResult, cold: &RunResult, n: usize, smoothing: f64) {
    let pps = |r: &RunResult| n as f64 / r.wall_s.max(1e-9);
    outln!(
        "work cost:    {}",
        if smoothing == 0.0 {
            "exact (smoothing 0)".to_string()
        } else {
            format!("smoothed, ε = {smoothing}")
        }
    );
    outln!(
        "continuation: {:8.1} s wall, {:6.3} points/s ({} of {} winners from a warm start)",
        cont.wall_s,
        pps(cont),
        c.warm_wins,
        c.both
    );
    outln!(
        "cold only:    {:8.1} s wall, {:6.3} points/s",
        cold.wall_s,
        pps(cold)
    );
    outln!(
        "speedup:      {:8.2}x   (goal ≥ 3)",
        cold.wall_s / cont.wall_s.max(1e-9)
    );
    if let (Some(a), Some(b)) = (cont.cpu_s, cold.cpu_s) {
        outln!(
            "CPU time:     {a:8.1} s continuation, {b:.1} s cold: {:.2}x (less sensitive to other load than wall time)",
            b / a.max(1e-9)
        );
    }
    outln!(
        "class agrees: {:7.1} %  ({} of {n}; goal ≥ 98 %)",
        100.0 * c.agree as f64 / n.max(1) as f64,
        c.agree
    );
    outln!(
        "max relative cost difference where classes agree: {:.2e} (goal ≤ 1e-3){}",
        c.max_rel,
        if c.worst.is_empty() {
            String::new()
        } else {
            format!(", at {}", c.worst)
        }
    );
    outln!(
        "continuation ranks below cold (ranked cost higher by more than {:.1} %) at {} points (goal 0), above at {}",
        100.0 * SAME_OPTIMUM_TOLERANCE,
        c.higher.len(),
        c.lower.len()
    );
}

/// Where the continuation run's time went: its (point, structure) rows by
/// why their cold starts ran (`net`, or a warm start alone), with the
/// summed search time of each kind (a sum over structures, which run in
/// parallel: more than the wall time), and the warm starts' iterations,
/// from the secant predictor and from the plain neighbour seed.
fn print_breakdown(records: &[Record]) {
    let mut kinds: std::collections::BTreeMap<&str, (usize, f64)> = Default::default();
    let (mut pred, mut plain) = ((0usize, 0u64), (0usize, 0u64));
    let mut skipped: std::collections::BTreeMap<&str, usize> = Default::default();
    let (mut across, mut across_won) = (0usize, 0usize);
    for rec in records {
        let best = rec.rows.iter().find(|w| w.winner);
        across += rec.rows.iter().filter(|w| w.across).count();
        across_won += best.is_some_and(|w| w.across) as usize;
    }
    for r in records.iter().flat_map(|r| &r.rows) {
        if let Some(k) = r.skipped_net.as_deref() {
            *skipped.entry(k).or_default() += 1;
        }
        let k = kinds
            .entry(r.net.as_deref().unwrap_or("warm alone"))
            .or_default();
        k.0 += 1;
        k.1 += r.time_s;
        if let Some(it) = r.warm_iterations {
            let p = if r.predicted { &mut pred } else { &mut plain };
            p.0 += 1;
            p.1 += it;
        }
    }
    let total: f64 = kinds.values().map(|k| k.1).sum();
    outln!("continuation rows by why cold starts ran (summed search time {total:.1} s):");
    for (k, (n, t)) in &kinds {
        outln!("  {k:<15} {n:4} rows {t:7.1} s");
    }
    if !skipped.is_empty() {
        outln!(
            "  nets skipped as dominated (> {:.0} % above the point's best, {:.0} % for asymmetric): {}",
            100.0 * gaitopt_sweep::point::DOMINATED_NET_MARGIN,
            100.0 * gaitopt_sweep::point::ASYMMETRIC_NET_MARGIN,
            skipped
                .iter()
                .map(|(k, n)| format!("{n} {k}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    outln!(
        "  across starts (from the other solved neighbour; in the rows' times): {across} rows ran one, {across_won} of them the point's winning row"
    );
    let mean = |(n, it): (usize, u64)| it as f64 / n.max(1) as f64;
    outln!(
        "warm starts: {} from the predictor ({:.1} iterations on average), {} from the neighbour ({:.1})",
        pred.0,
        mean(pred),
        plain.0,
        mean(plain)
    );
}
