//! `gaitopt bench jitter`: the setpoint stream's tick lateness, idle and
//! with a stride being solved in the background, as the node's setpoint
//! thread ticks (absolute deadlines at `--rate-hz`, one advance per tick)
//! and its resolver solves (one thread). The background solves must not
//! delay the ticks: the goal is a p99 lateness with solves within 20 % of
//! the idle one. `--fifo` ticks under SCHED_FIFO, as the node's
//! `setpoint_priority` does: under the default scheduler a tick that wakes
//! on the core a solve runs on may wait out the scheduler's wakeup
//! granularity (about 2 ms on the 2-core test machine).

use super::bench_resolve::{quantile, walking_library, STRIDE};
use clap::Args;
use gaitopt_sweep::reference::{solve_at, ResolveSpec, Robot, Stream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `gaitopt bench jitter` flags.
#[derive(Debug, Args)]
pub struct BenchJitterArgs {
    /// Tick rate, Hz, in [1, 1000].
    #[arg(long, default_value_t = 500.0)]
    pub rate_hz: f64,
    /// Seconds of ticks per phase (idle, then with solves), in (0, 600].
    #[arg(long, default_value_t = 5.0)]
    pub seconds: f64,
    /// Intervals of the library and of the background solves, in [4, 2000].
    #[arg(long, default_value_t = 60)]
    pub intervals: usize,
    /// Tick under SCHED_FIFO at this priority, 1–99 (as the node's
    /// `setpoint_priority`); a refusal is an error. [default: normal
    /// scheduling]
    #[arg(long, value_name = "PRIORITY")]
    pub fifo: Option<u32>,
}

/// Lateness of each tick past its deadline, µs, sorted; and the longest
/// advance of the stream, µs.
fn tick(stream: &mut Stream, rate_hz: f64, seconds: f64) -> (Vec<f64>, f64) {
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let start = Instant::now();
    let ticks = (seconds * rate_hz).round() as u32;
    let mut late = Vec::with_capacity(ticks as usize);
    let mut last = start;
    let mut work: f64 = 0.0;
    for k in 1..=ticks {
        let deadline = start + period * k;
        if let Some(wait) = deadline.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        let now = Instant::now();
        late.push(now.saturating_duration_since(deadline).as_secs_f64() * 1e6);
        let sp = stream.advance(now.duration_since(last).as_secs_f64());
        std::hint::black_box(sp);
        work = work.max(now.elapsed().as_secs_f64() * 1e6);
        last = now;
    }
    late.sort_by(f64::total_cmp);
    (late, work)
}

/// Run the benchmark; returns the exit code.
pub fn run(args: BenchJitterArgs) -> i32 {
    let rate_ok = (1.0..=1000.0).contains(&args.rate_hz);
    // at least one tick per phase
    let seconds_ok = args.seconds <= 600.0 && args.seconds * args.rate_hz >= 1.0;
    if !rate_ok || !seconds_ok || !(4..=gaitopt::spec::MAX_INTERVALS).contains(&args.intervals) {
        errln!("error: --rate-hz must be in [1, 1000], --seconds in [1/rate, 600] (a tick at least), --intervals in [4, 2000]");
        return super::EXIT_BAD_INPUT;
    }
    let (lib, base) = match walking_library(&[0.2, 0.3, 0.4, 0.5], args.intervals) {
        Ok((l, b)) => (Arc::new(l), b),
        Err(e) => {
            errln!("error: building the library: {e}");
            return 1;
        }
    };
    let robot = Robot::new(0.9, 30.0, 9.81).expect("a valid robot");
    let mut stream = match Stream::new(Arc::clone(&lib), robot, 0.5, 0.3 * robot.velocity_mps()) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: {e}");
            return 1;
        }
    };
    println!(
        "setpoint tick lateness at {} Hz, {} s per phase (a walking library of {} gaits at {} intervals; \
         background: warm re-solves on one thread, as the node's resolver)",
        args.rate_hz,
        args.seconds,
        lib.len(),
        args.intervals
    );
    // the background: solve stride after stride between library speeds,
    // on a thread started before the tick thread takes SCHED_FIFO (so it
    // and its pool keep normal priority, as the node's resolver does);
    // it waits for `go`
    let stop = Arc::new(AtomicBool::new(false));
    let go = Arc::new(AtomicBool::new(false));
    let solves = Arc::new(AtomicU64::new(0));
    let worker = {
        let (stop, go, solves, lib) = (
            Arc::clone(&stop),
            Arc::clone(&go),
            Arc::clone(&solves),
            Arc::clone(&lib),
        );
        let problem = ResolveSpec {
            base,
            stride: STRIDE,
        };
        std::thread::Builder::new()
            .name("bench-solve".into())
            .spawn(move || {
                while !go.load(Ordering::Relaxed) && !stop.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(5));
                }
                let mut k = 0u64;
                while !stop.load(Ordering::Relaxed) {
                    let v = 0.2 + 0.3 * ((k as f64 * 0.618_034).fract());
                    if solve_at(&lib, &problem, v, 1, Duration::from_secs(30)).is_ok() {
                        solves.fetch_add(1, Ordering::Relaxed);
                    }
                    k += 1;
                }
            })
            .expect("a thread")
    };
    if let Some(p) = args.fifo {
        if let Err(e) = gaitopt_sweep::reference::realtime::set_fifo(p) {
            errln!("error: --fifo: {e}");
            stop.store(true, Ordering::Relaxed);
            return 1;
        }
    }
    println!(
        "tick thread: {}",
        gaitopt_sweep::reference::realtime::current_policy()
    );
    let (idle, idle_work) = tick(&mut stream, args.rate_hz, args.seconds);
    go.store(true, Ordering::Relaxed);
    let (busy, busy_work) = tick(&mut stream, args.rate_hz, args.seconds);
    stop.store(true, Ordering::Relaxed);
    let _ = worker.join();
    for (name, v, w) in [
        ("idle", &idle, idle_work),
        ("with solves", &busy, busy_work),
    ] {
        println!(
            "{name:>12}: {} ticks, lateness p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; longest tick's work {w:.1} µs",
            v.len(),
            quantile(v, 0.5),
            quantile(v, 0.99),
            v[v.len() - 1]
        );
    }
    let ratio = quantile(&busy, 0.99) / quantile(&idle, 0.99).max(1e-3);
    println!(
        "p99 with {} background solves / idle p99: {ratio:.2} (goal ≤ 1.20)",
        solves.load(Ordering::Relaxed)
    );
    0
}
