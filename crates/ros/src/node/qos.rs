//! The QoS profiles of the node's endpoints, chosen to match what rclpy and
//! rclcpp clients use by default.

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;
use std::time::Duration;

/// Reliable, transient-local, keep-last-1: late subscribers get the last gait.
pub fn latched_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Sensor-data QoS of `~/setpoint` (rclpy's `qos_profile_sensor_data`
/// with depth 1): best effort, volatile, keep last 1. A late or lost
/// setpoint is replaced by the next one; nothing queues.
pub fn sensor_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

/// QoS of the `~/cmd_vel` subscription: best effort, volatile, keep last
/// 10. A best-effort reader matches both reliable (rclpy's default) and
/// best-effort (teleop with sensor QoS) publishers.
pub fn command_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// rclpy's service default: reliable, volatile, keep-last 10. Also the
/// QoS of `/diagnostics` and of the action's feedback.
pub(super) fn service_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}
