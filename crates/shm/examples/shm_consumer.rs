//! Receive optimal gaits from `gaitopt solve --publish-shm` (or the ROS node)
//! over iceoryx2 shared memory and print a summary of each.
//!
//! ```sh
//! cargo run --release --example shm_consumer -- --count 1 --timeout 30
//! ```
//!
//! Exit codes: 0 when `--count` gaits arrived (or on SIGINT/SIGTERM without
//! `--count`), 1 on `--timeout` before that, 2 on an error.

use clap::Parser;
use gaitopt_shm::{phase_kind, GaitSubscriber, WaitEnd, DEFAULT_SERVICE_NAME};
use std::time::{Duration, Instant};

/// Print every optimal gait published on a gaitopt shared-memory service.
#[derive(Debug, Parser)]
struct Args {
    /// iceoryx2 service name.
    #[arg(long, default_value = DEFAULT_SERVICE_NAME)]
    service: String,
    /// Exit after this many gaits. [default: run until SIGINT/SIGTERM]
    #[arg(long)]
    count: Option<u64>,
    /// Give up (exit code 1) after this many seconds.
    #[arg(long, value_name = "SECS")]
    timeout: Option<f64>,
    /// Poll period in milliseconds.
    #[arg(long, default_value_t = 5)]
    poll_ms: u64,
}

fn main() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    std::process::exit(run(&args));
}

fn run(args: &Args) -> i32 {
    let timeout = match args.timeout {
        Some(t) if t.is_finite() && t >= 0.0 => Some(Duration::from_secs_f64(t)),
        Some(t) => {
            eprintln!("error: invalid --timeout {t}: must be a finite number of seconds ≥ 0");
            return 2;
        }
        None => None,
    };
    let sub = match GaitSubscriber::new(&args.service) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    eprintln!("listening on `{}`", args.service);
    let start = Instant::now();
    let mut received = 0u64;
    loop {
        loop {
            match sub.receive() {
                Ok(Some(g)) => {
                    let h = &g.header;
                    let phases: Vec<String> = g
                        .phases()
                        .iter()
                        .map(|p| format!("{}:{:.4}", phase_kind::symbol(p.kind), p.duration))
                        .collect();
                    let age_ms = gaitopt_shm::now_ns().saturating_sub(h.stamp_ns) as f64 * 1e-6;
                    println!(
                        "gait #{} stamp_ns={} age_ms={age_ms:.3} model={} cost_model={} structure=\"{}\" V={} D={} cost={} W+={} W-={} samples={} phases=[{}] knee={} symmetric={}",
                        h.sequence,
                        h.stamp_ns,
                        h.model(),
                        h.cost_model(),
                        h.structure(),
                        h.speed,
                        h.stride_length,
                        h.cost,
                        h.positive_work,
                        h.negative_work,
                        h.sample_count,
                        phases.join(" "),
                        g.has_knee_data(),
                        h.flags & gaitopt_shm::FLAG_SYMMETRIC != 0,
                    );
                    received += 1;
                    if args.count.is_some_and(|n| received >= n) {
                        return 0;
                    }
                }
                Ok(None) => break,
                Err(e) => {
                    eprintln!("error: {e}");
                    return 2;
                }
            }
        }
        if timeout.is_some_and(|t| start.elapsed() >= t) {
            eprintln!("timeout: {received} gait(s) received");
            return 1;
        }
        if sub.wait(Duration::from_millis(args.poll_ms.max(1))) == WaitEnd::Terminated {
            return 0;
        }
    }
}
