//! `gaitopt bench resolve`: the latency of a stride solved between library
//! speeds, warm from the neighbouring library gaits, as the setpoint
//! stream's background worker solves it (one thread). A walking library
//! (springless telescoping, exact work cost, D = 2.5 V^0.6) is built at
//! each interval count, then every midpoint between library speeds, and
//! points at a quarter and three quarters, is solved once; p50, p99 and
//! the largest latency are printed per interval count.

use clap::Args;
use gaitopt::search::SearchOptions;
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::reference::{solve_at, Library, ResolveSpec, StrideLaw};
use std::time::{Duration, Instant};

/// `gaitopt bench resolve` flags.
#[derive(Debug, Args)]
pub struct BenchResolveArgs {
    /// Interval counts per single-stance phase to measure, each in [4, 2000].
    #[arg(long, value_delimiter = ',', default_value = "60,120")]
    pub intervals: Vec<usize>,
    /// Library speeds V (non-dimensional): `a:b:n`, ends included.
    #[arg(long, default_value = "0.2:0.5:7")]
    pub speeds: String,
    /// Threads of one solve (the stream's worker uses 1).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

/// `a:b:n` → n values from a to b.
fn parse_speeds(s: &str) -> Result<Vec<f64>, String> {
    let p: Vec<&str> = s.split(':').collect();
    let bad = || format!("--speeds {s:?}: expected a:b:n with 0 < a < b and n ≥ 2");
    if p.len() != 3 {
        return Err(bad());
    }
    let (a, b): (f64, f64) = (
        p[0].parse().map_err(|_| bad())?,
        p[1].parse().map_err(|_| bad())?,
    );
    let n: usize = p[2].parse().map_err(|_| bad())?;
    if !(a > 0.0 && b > a && b.is_finite() && n >= 2) {
        return Err(bad());
    }
    Ok((0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect())
}

/// The stride law of the benchmark libraries: D = 2.5 V^0.6.
pub(crate) const STRIDE: StrideLaw = StrideLaw::Power {
    coefficient: 2.5,
    exponent: 0.6,
};

/// The benchmarks' walking library at `speeds`: springless telescoping,
/// exact work cost, [`STRIDE`], `intervals` per single stance; with the
/// base spec it was built from.
pub(crate) fn walking_library(
    speeds: &[f64],
    intervals: usize,
) -> Result<(Library, ProblemSpec), gaitopt_sweep::reference::LibraryError> {
    let mut base = ProblemSpec::new(speeds[0], 1.0);
    base.solver.intervals = intervals;
    let lib = Library::build(&base, speeds, STRIDE, &SearchOptions::default(), &|_, _| {})?;
    Ok((lib, base))
}

/// The q-quantile (nearest rank) of sorted `v`.
pub(crate) fn quantile(v: &[f64], q: f64) -> f64 {
    let i = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[i]
}

/// Run the benchmark; returns the exit code.
pub fn run(args: BenchResolveArgs) -> i32 {
    let speeds = match parse_speeds(&args.speeds) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: {e}");
            return super::EXIT_BAD_INPUT;
        }
    };
    if args.intervals.is_empty()
        || args
            .intervals
            .iter()
            .any(|n| !(4..=gaitopt::spec::MAX_INTERVALS).contains(n))
        || args.threads == 0
    {
        errln!("error: every --intervals must be in [4, 2000], --threads at least 1");
        return super::EXIT_BAD_INPUT;
    }
    println!(
        "warm re-solve latency (springless telescoping, exact work cost, D = 2.5 V^0.6; \
         library at V = {}; {} thread(s) per solve)",
        args.speeds, args.threads
    );
    for &n in &args.intervals {
        let t0 = Instant::now();
        let (lib, base) = match walking_library(&speeds, n) {
            Ok(l) => l,
            Err(e) => {
                errln!("error: building the library at {n} intervals: {e}");
                return 1;
            }
        };
        let build_s = t0.elapsed().as_secs_f64();
        let problem = ResolveSpec {
            base,
            stride: STRIDE,
        };
        let mut lat = Vec::new();
        let mut failed = 0;
        for w in speeds.windows(2) {
            for f in [0.25, 0.5, 0.75] {
                let v = w[0] + f * (w[1] - w[0]);
                let t = Instant::now();
                match solve_at(&lib, &problem, v, args.threads, Duration::from_secs(30)) {
                    Ok(_) => lat.push(t.elapsed().as_secs_f64() * 1e3),
                    Err(e) => {
                        failed += 1;
                        errln!("warning: V = {v:.4} at {n} intervals: {e}");
                    }
                }
            }
        }
        if lat.is_empty() {
            errln!("error: no solve succeeded at {n} intervals");
            return 1;
        }
        lat.sort_by(f64::total_cmp);
        println!(
            "intervals {n:4}: {} solves, p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms, {failed} failed \
             (library of {} gaits built in {build_s:.1} s)",
            lat.len(),
            quantile(&lat, 0.5),
            quantile(&lat, 0.99),
            lat[lat.len() - 1],
            lib.len(),
        );
    }
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_and_quantiles() {
        assert_eq!(
            parse_speeds("0.2:0.4:3").unwrap(),
            vec![0.2, 0.30000000000000004, 0.4]
        );
        assert!(parse_speeds("0.4:0.2:3").is_err() && parse_speeds("x").is_err());
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(
            (quantile(&v, 0.5), quantile(&v, 0.99), quantile(&v, 1.0)),
            (50.0, 99.0, 100.0)
        );
    }
}
