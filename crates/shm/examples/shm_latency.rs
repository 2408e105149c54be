//! Publish-to-receive latency of the gait service: a publisher and a
//! busy-polling subscriber in one process, on two threads, ping-pong (the
//! next gait is published once the previous one arrived).
//!
//! ```sh
//! cargo run --release --example shm_latency -- --gaits 1000
//! ```
//!
//! Latency = from the start of `GaitPublisher::publish` (which writes the
//! whole 426 kB message in place, then sends) to `GaitSubscriber::receive`
//! returning it in the other thread.

use clap::Parser;
use gaitopt::search::{optimize, SearchOptions};
use gaitopt::spec::ProblemSpec;
use gaitopt_shm::{GaitPublisher, GaitSubscriber};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

#[derive(Debug, Parser)]
struct Args {
    /// Gaits to publish.
    #[arg(long, default_value_t = 1000)]
    gaits: u64,
    /// Collocation intervals of the published gait (fig. 4a walking).
    #[arg(long, default_value_t = 240)]
    intervals: usize,
    /// Service name. [default: gaitopt-bench/<pid>]
    #[arg(long)]
    service: Option<String>,
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn main() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    if args.gaits == 0 {
        eprintln!("error: --gaits must be at least 1");
        std::process::exit(2);
    }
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
    let service = args
        .service
        .clone()
        .unwrap_or_else(|| format!("gaitopt-bench/{}", std::process::id()));
    let publisher = match GaitPublisher::new(&service) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let t0 = Instant::now();
    let received = Arc::new(AtomicU64::new(0));
    let recv_ns: Arc<Vec<AtomicU64>> =
        Arc::new((0..=args.gaits).map(|_| AtomicU64::new(0)).collect());
    let ready = Arc::new(Barrier::new(2));
    let n = args.gaits;
    let sub_thread = {
        let (received, recv_ns, ready, service) = (
            received.clone(),
            recv_ns.clone(),
            ready.clone(),
            service.clone(),
        );
        std::thread::spawn(move || {
            let sub = GaitSubscriber::new(&service).expect("subscriber");
            ready.wait();
            let mut got = 0;
            let deadline = Instant::now() + Duration::from_secs(60);
            while got < n && Instant::now() < deadline {
                match sub.receive() {
                    Ok(Some(g)) => {
                        let now = t0.elapsed().as_nanos() as u64;
                        let seq = g.header.sequence;
                        if seq as usize <= n as usize {
                            recv_ns[seq as usize].store(now, Ordering::Release);
                        }
                        drop(g);
                        got += 1;
                        received.store(seq, Ordering::Release);
                    }
                    Ok(None) => std::hint::spin_loop(),
                    Err(e) => panic!("receive: {e}"),
                }
            }
        })
    };
    ready.wait();
    publisher.update_connections().expect("connect");
    let mut send_ns = vec![0u64; n as usize + 1];
    let mut publish_cost = Vec::with_capacity(n as usize);
    for i in 1..=n {
        let start = t0.elapsed().as_nanos() as u64;
        let seq = publisher.publish(&sol).expect("publish");
        publish_cost.push((t0.elapsed().as_nanos() as u64 - start) as f64 * 1e-3);
        assert_eq!(seq, i);
        send_ns[i as usize] = start;
        let wait_start = Instant::now();
        while received.load(Ordering::Acquire) < i {
            std::hint::spin_loop();
            if wait_start.elapsed() > Duration::from_secs(5) {
                eprintln!("error: gait {i} not received within 5 s");
                std::process::exit(1);
            }
        }
    }
    sub_thread.join().expect("subscriber thread");
    let mut lat: Vec<f64> = (1..=n as usize)
        .map(|i| (recv_ns[i].load(Ordering::Acquire) - send_ns[i]) as f64 * 1e-3)
        .collect();
    lat.sort_by(f64::total_cmp);
    publish_cost.sort_by(f64::total_cmp);
    println!(
        "shm latency over {n} gaits ({} samples, {} bytes/message):",
        sol.gait.samples.t.len(),
        gaitopt_shm::GaitMessage::SIZE
    );
    println!(
        "  publish-to-receive  median {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        pct(&lat, 0.5),
        pct(&lat, 0.99),
        lat[lat.len() - 1]
    );
    println!(
        "  publish() call      median {:.1} µs, p99 {:.1} µs",
        pct(&publish_cost, 0.5),
        pct(&publish_cost, 0.99)
    );
}
