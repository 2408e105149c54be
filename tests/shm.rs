//! Shared-memory output: publish/receive round trip bit for bit,
//! late joiners, the too-large-payload refusal and the open errors.
//!
//! Every test uses its own service name (pid + test), so parallel runs don't
//! cross; publishers and subscribers are dropped at the end of each test,
//! which removes the service.

use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;
use gaitopt_cli::shm::predicted_sample_count;
use gaitopt_shm::{
    self as shm, structure_code, GaitMessage, GaitPublisher, GaitSubscriber, ShmOpenError,
    ShmPublishError, FLAG_KNEE_DATA, MAX_SAMPLES, SAMPLE_FIELDS,
};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

fn service(test: &str) -> String {
    format!("gaitopt-test/{}/{test}", std::process::id())
}

/// A quick walking gait (fig. 4a, 20 intervals, one start), solved once.
fn solution() -> &'static Solution {
    static SOL: OnceLock<Solution> = OnceLock::new();
    SOL.get_or_init(|| {
        let mut spec = ProblemSpec::default_case();
        spec.solver.intervals = 20;
        spec.solver.starts = 1;
        spec.structure = "s1 d s2 d".parse().unwrap();
        optimize(&spec, &SearchOptions::default(), &|_| {}).expect("fig. 4a solves")
    })
}

fn receive_within(sub: &GaitSubscriber, d: Duration) -> Option<shm::GaitSample> {
    let start = Instant::now();
    while start.elapsed() < d {
        if let Some(s) = sub.receive().expect("receive") {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    None
}

fn sample_arrays(sol: &Solution) -> Vec<&Vec<f64>> {
    let s = &sol.gait.samples;
    vec![
        &s.t,
        &s.x,
        &s.y,
        &s.vx,
        &s.vy,
        &s.leg_force_1,
        &s.leg_force_2,
        &s.leg_length_1,
        &s.leg_length_2,
        &s.knee_angle_1,
        &s.knee_angle_2,
        &s.knee_moment_1,
        &s.knee_moment_2,
    ]
}

fn assert_same(msg: &GaitMessage, sol: &Solution, seq: u64) {
    let h = &msg.header;
    let g = &sol.gait;
    assert_eq!(h.layout_version, shm::LAYOUT_VERSION);
    assert_eq!(h.sequence, seq);
    assert_eq!(h.model(), sol.model);
    assert_eq!(h.cost_model(), sol.cost_model);
    assert_eq!(h.structure(), g.structure);
    assert_eq!(h.structure_code, structure_code::WALK);
    assert_eq!(h.speed.to_bits(), sol.speed.to_bits());
    assert_eq!(h.stride_length.to_bits(), sol.stride_length.to_bits());
    assert_eq!(h.period.to_bits(), sol.period.to_bits());
    assert_eq!(h.cost.to_bits(), g.cost.to_bits());
    assert_eq!(h.positive_work.to_bits(), g.positive_work.to_bits());
    assert_eq!(h.negative_work.to_bits(), g.negative_work.to_bits());
    assert_eq!(h.foot_positions, g.foot_positions);
    assert_eq!(h.sample_count as usize, g.samples.t.len());
    assert_eq!(msg.phases().len(), g.phases.len());
    for (p, q) in msg.phases().iter().zip(&g.phases) {
        assert_eq!(shm::phase_kind::symbol(p.kind), q.kind.symbol());
        assert_eq!(p.start.to_bits(), q.start.to_bits());
        assert_eq!(p.duration.to_bits(), q.duration.to_bits());
    }
    assert_eq!(msg.has_knee_data(), !g.samples.knee_angle_1.is_empty());
    for (name, want) in SAMPLE_FIELDS.iter().zip(sample_arrays(sol)) {
        let got = msg.samples(name).unwrap();
        if want.is_empty() {
            assert!(got.iter().all(|v| *v == 0.0), "{name}: zeros without data");
        } else {
            let a: Vec<u64> = got.iter().map(|v| v.to_bits()).collect();
            let b: Vec<u64> = want.iter().map(|v| v.to_bits()).collect();
            assert_eq!(a, b, "{name}");
        }
    }
    // beyond sample_count: zeros
    for (i, arr) in msg.arrays().iter().enumerate() {
        assert!(
            arr[msg.len()..].iter().all(|v| *v == 0.0),
            "tail of {}",
            SAMPLE_FIELDS[i]
        );
    }
}

#[test]
fn publish_receive_round_trip_is_bit_exact() {
    let sol = solution();
    let name = service("round_trip");
    let sub = GaitSubscriber::new(&name).unwrap();
    let publisher = GaitPublisher::new(&name).unwrap();
    assert_eq!(publisher.last_sequence(), 0);
    for seq in 1..=3 {
        assert_eq!(publisher.publish(sol).unwrap(), seq);
        let got = receive_within(&sub, Duration::from_secs(2)).expect("gait arrives");
        assert_same(&got, sol, seq);
        assert!(got.header.stamp_ns > 0);
    }
    assert_eq!(publisher.last_sequence(), 3);
}

#[test]
fn a_late_subscriber_gets_the_latest_gait() {
    let sol = solution();
    let name = service("late");
    let publisher = GaitPublisher::new(&name).unwrap();
    publisher.publish(sol).unwrap();
    publisher.publish(sol).unwrap();
    let sub = GaitSubscriber::new(&name).unwrap();
    publisher.update_connections().unwrap();
    let got = receive_within(&sub, Duration::from_secs(2)).expect("history");
    assert_same(&got, sol, 2);
    drop(got);
    assert!(sub.receive().unwrap().is_none(), "history size is 1");
}

#[test]
fn background_updates_serve_late_subscribers_without_publishing() {
    let sol = solution();
    let name = service("background");
    let mut publisher = GaitPublisher::new(&name).unwrap();
    publisher
        .start_background_updates(Duration::from_millis(10))
        .unwrap();
    publisher.publish(sol).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    let sub = GaitSubscriber::new(&name).unwrap();
    let got = receive_within(&sub, Duration::from_secs(2)).expect("served by the thread");
    assert_same(&got, sol, 1);
    drop(got);
    publisher.stop_background_updates();
    // publishing still works after the thread stopped
    assert_eq!(publisher.publish(sol).unwrap(), 2);
    assert_eq!(
        receive_within(&sub, Duration::from_secs(2))
            .unwrap()
            .header
            .sequence,
        2
    );
}

#[test]
fn a_gait_with_more_samples_than_fit_is_refused_and_nothing_is_sent() {
    let sol = solution();
    let name = service("too_large");
    let sub = GaitSubscriber::new(&name).unwrap();
    let publisher = GaitPublisher::new(&name).unwrap();
    let mut big = sol.clone();
    let s = &mut big.gait.samples;
    for a in [
        &mut s.t,
        &mut s.x,
        &mut s.y,
        &mut s.vx,
        &mut s.vy,
        &mut s.leg_force_1,
        &mut s.leg_force_2,
        &mut s.leg_length_1,
        &mut s.leg_length_2,
    ] {
        a.resize(MAX_SAMPLES + 1, 0.5);
    }
    match publisher.publish(&big) {
        Err(ShmPublishError::PayloadTooLarge { samples, max }) => {
            assert_eq!((samples, max), (MAX_SAMPLES + 1, MAX_SAMPLES));
        }
        other => panic!("expected PayloadTooLarge, got {other:?}"),
    }
    assert!(shm::check_fits(&big).is_err());
    assert_eq!(publisher.last_sequence(), 0);
    std::thread::sleep(Duration::from_millis(20));
    assert!(sub.receive().unwrap().is_none(), "nothing was sent");

    // exactly MAX_SAMPLES fits, bit for bit
    let mut full = big.clone();
    let s = &mut full.gait.samples;
    for a in [
        &mut s.t,
        &mut s.x,
        &mut s.y,
        &mut s.vx,
        &mut s.vy,
        &mut s.leg_force_1,
        &mut s.leg_force_2,
        &mut s.leg_length_1,
        &mut s.leg_length_2,
    ] {
        a.truncate(MAX_SAMPLES);
    }
    assert_eq!(publisher.publish(&full).unwrap(), 1);
    let got = receive_within(&sub, Duration::from_secs(2)).unwrap();
    assert_eq!(got.len(), MAX_SAMPLES);
    assert_eq!(got.samples("t").unwrap(), &full.gait.samples.t[..]);
}

#[test]
fn inconsistent_arrays_are_refused() {
    let mut bad = solution().clone();
    bad.gait.samples.vy.pop();
    assert!(matches!(
        shm::check_fits(&bad),
        Err(ShmPublishError::InconsistentSamples { field: "vy", .. })
    ));
    let mut knee = solution().clone();
    knee.gait.samples.knee_angle_1 = vec![1.0; 3];
    assert!(matches!(
        shm::check_fits(&knee),
        Err(ShmPublishError::InconsistentSamples { .. })
    ));
}

#[test]
fn knee_arrays_are_carried_and_flagged() {
    let mut sol = solution().clone();
    let n = sol.gait.samples.t.len();
    let s = &mut sol.gait.samples;
    s.knee_angle_1 = (0..n).map(|i| i as f64 * 0.25).collect();
    s.knee_angle_2 = (0..n).map(|i| -(i as f64)).collect();
    s.knee_moment_1 = (0..n).map(|i| (i as f64).sin()).collect();
    s.knee_moment_2 = (0..n).map(|i| (i as f64).cos()).collect();
    let mut msg = GaitMessage::boxed_zeroed();
    msg.fill(&sol, 7, 1).unwrap();
    assert_ne!(msg.header.flags & FLAG_KNEE_DATA, 0);
    assert_same(&msg, &sol, 7);
}

#[test]
fn a_second_publisher_on_the_same_service_is_refused() {
    let name = service("second_publisher");
    let _first = GaitPublisher::new(&name).unwrap();
    match GaitPublisher::new(&name) {
        Err(e @ ShmOpenError::PublisherExists { .. }) => {
            assert!(e.to_string().contains(&name), "{e}");
        }
        other => panic!("expected PublisherExists, got {other:?}"),
    }
}

#[test]
fn a_service_with_incompatible_settings_is_a_clear_error() {
    use iceoryx2::prelude::*;
    let name = service("incompatible");
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    // someone created the service without history
    let _svc = node
        .service_builder(&ServiceName::new(&name).unwrap())
        .publish_subscribe::<GaitMessage>()
        .history_size(0)
        .subscriber_max_buffer_size(1)
        .create()
        .unwrap();
    match GaitPublisher::new(&name) {
        Err(e @ ShmOpenError::Incompatible { .. }) => {
            let text = e.to_string();
            assert!(text.contains("history_size = 1"), "{text}");
            assert!(text.contains(&name), "{text}");
        }
        other => panic!("expected Incompatible, got {other:?}"),
    }
    // and a different payload type under the same name
    let name2 = service("incompatible_type");
    let _svc2 = node
        .service_builder(&ServiceName::new(&name2).unwrap())
        .publish_subscribe::<u64>()
        .create()
        .unwrap();
    assert!(matches!(
        GaitSubscriber::new(&name2),
        Err(ShmOpenError::Incompatible { .. })
    ));
}

#[test]
fn bad_service_names_are_errors_not_panics() {
    assert!(matches!(
        GaitPublisher::new(""),
        Err(ShmOpenError::InvalidServiceName { .. })
    ));
    let long = "x".repeat(100_000);
    assert!(matches!(
        shm::service_name(&long),
        Err(ShmOpenError::InvalidServiceName { .. })
    ));
}

#[test]
fn the_predicted_sample_count_matches_the_solution() {
    let sol = solution();
    let st = sol.gait.structure.parse().unwrap();
    assert_eq!(
        predicted_sample_count(&st, &sol.spec),
        sol.gait.samples.t.len()
    );
}

#[test]
fn the_publisher_can_move_to_another_thread() {
    fn assert_send<T: Send>() {}
    assert_send::<GaitPublisher>();
    let name = service("moved");
    let publisher = GaitPublisher::new(&name).unwrap();
    let sub = GaitSubscriber::new(&name).unwrap();
    let sol = solution().clone();
    std::thread::spawn(move || publisher.publish(&sol).unwrap())
        .join()
        .unwrap();
    // the publisher was dropped with the thread; the gait was delivered before
    let got = receive_within(&sub, Duration::from_secs(2));
    assert!(got.is_some_and(|g| g.header.sequence == 1));
}
