//! A latched ROS topic (reliable, TRANSIENT_LOCAL, keep last 1) keeps only
//! its last sample while nobody subscribes (vendor/rustdds patch 3).
//!
//! Before the patch the rustdds writer kept every sample up to its
//! 8192-sample resource limit: gaitopt_node grew by one GaitTrajectory per
//! solve while no one subscribed to `reference_trajectory`. Here 300 messages
//! of ~100 kB are published with the node's own QoS ([`latched_qos`]); kept,
//! they would be 30 MB of resident memory. Its own test binary, so that no
//! other test's allocations blur the process's RSS.

use gaitopt_ros::msgs::{GaitTrajectory, PACKAGE};
use gaitopt_ros::node::latched_qos;
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions};
use rustdds::DomainParticipantBuilder;
use std::net::{IpAddr, Ipv4Addr};

fn rss_kb() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("VmRSS")
}

#[test]
fn latched_writer_keeps_only_its_depth_without_subscribers() {
    // loopback only; the topic name is unique per process, so that another
    // copy of the suite on the same domain never matches it
    let participant = DomainParticipantBuilder::new(231)
        .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
        .same_host_loopback(true)
        .build()
        .expect("participant");
    let context = Context::from_domain_participant(participant).expect("context");
    let mut node = context
        .new_node(
            NodeName::new("/", &format!("latched_mem_{}", std::process::id())).unwrap(),
            NodeOptions::new(),
        )
        .expect("node");
    let topic = node
        .create_topic(
            &Name::new("/", &format!("latched_mem_{}", std::process::id())).unwrap(),
            MessageTypeName::new(PACKAGE, "GaitTrajectory"),
            &latched_qos(),
        )
        .expect("topic");
    let publisher = node
        .create_publisher::<GaitTrajectory>(&topic, None)
        .expect("publisher");
    let msg = |i: usize| GaitTrajectory {
        structure: format!("sample {i}"),
        t: (0..12_500).map(|k| (k + i) as f64).collect(), // 100 kB
        ..GaitTrajectory::default()
    };
    // warm up: the first samples and the event loop's buffers
    for i in 0..20 {
        publisher.publish(msg(i)).expect("publish");
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let before = rss_kb();
    for i in 20..320 {
        publisher.publish(msg(i)).expect("publish");
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let growth = rss_kb().saturating_sub(before);
    eprintln!("RSS growth over 300 latched samples of 100 kB, no subscriber: {growth} kB");
    // kept, they would be ~30 000 kB
    assert!(
        growth < 5_000,
        "the latched writer kept its samples: +{growth} kB"
    );

    // control: the measurement sees retained samples. A KeepAll writer must
    // keep them (for late joiners), so the same 300 samples show up in RSS.
    let keep_all = latched_qos().history(ros2_client::qos::History::KeepAll);
    let topic = node
        .create_topic(
            &Name::new("/", &format!("latched_mem_all_{}", std::process::id())).unwrap(),
            MessageTypeName::new(PACKAGE, "GaitTrajectory"),
            &keep_all,
        )
        .expect("topic");
    let publisher = node
        .create_publisher::<GaitTrajectory>(&topic, None)
        .expect("publisher");
    let before = rss_kb();
    for i in 0..300 {
        publisher.publish(msg(i)).expect("publish");
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let kept = rss_kb().saturating_sub(before);
    eprintln!("control, KeepAll writer: +{kept} kB");
    assert!(
        kept > 20_000,
        "the RSS measurement missed 30 MB of kept samples: +{kept} kB"
    );
}
