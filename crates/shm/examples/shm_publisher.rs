//! A stream of gaits on the shared-memory service, as the ROS node would
//! publish them: solve fig. 4a once, then publish it `--count` times every
//! `--period-ms`, with background connection updates. Used by the tests of
//! consumer crashes; also a template for embedding [`GaitPublisher`].
//!
//! ```sh
//! cargo run --release --example shm_publisher -- --count 100 --period-ms 50
//! ```

use clap::Parser;
use gaitopt::search::{optimize, SearchOptions};
use gaitopt::spec::ProblemSpec;
use gaitopt_shm::{GaitPublisher, WaitEnd, DEFAULT_SERVICE_NAME, DEFAULT_UPDATE_PERIOD};
use std::time::Duration;

#[derive(Debug, Parser)]
struct Args {
    /// iceoryx2 service name.
    #[arg(long, default_value = DEFAULT_SERVICE_NAME)]
    service: String,
    /// Gaits to publish.
    #[arg(long, default_value_t = 100)]
    count: u64,
    /// Milliseconds between gaits.
    #[arg(long, default_value_t = 50)]
    period_ms: u64,
    /// Collocation intervals (fig. 4a walking, one start).
    #[arg(long, default_value_t = 60)]
    intervals: usize,
}

fn main() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    let mut spec = ProblemSpec::default_case();
    spec.solver.intervals = args.intervals;
    spec.solver.starts = 1;
    spec.structure = "s1 d s2 d".parse().expect("valid structure");
    let sol = match optimize(&spec, &SearchOptions::default(), &|_| {}) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let mut publisher = match GaitPublisher::new(&args.service) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(3);
        }
    };
    if let Err(e) = publisher.start_background_updates(DEFAULT_UPDATE_PERIOD) {
        eprintln!("error: {e}");
        std::process::exit(3);
    }
    for i in 1..=args.count {
        match publisher.publish(&sol) {
            Ok(seq) => println!(
                "published #{seq} to {} subscriber(s)",
                publisher.subscriber_count()
            ),
            Err(e) => {
                eprintln!("error: publishing gait {i}: {e}");
                std::process::exit(3);
            }
        }
        if publisher.wait(Duration::from_millis(args.period_ms)) == WaitEnd::Terminated {
            println!("terminated by signal");
            return;
        }
    }
    println!("done: {} gaits", publisher.last_sequence());
}
