//! The setpoint stream on shared memory: one fixed-layout
//! [`SetpointMessage`] per control tick on the iceoryx2 service
//! [`DEFAULT_SETPOINT_SERVICE_NAME`] (`docs/shm.md`, `docs/gaitopt_shm.h`,
//! `tools/shm_setpoint.py`).
//!
//! The message carries exactly what `gaitopt_msgs/msg/GaitSetpoint` carries
//! (SI units of the robot, x forward, z up), plus a sequence number and a
//! monotonic time for consumers that measure their own latency.

use super::{ShmOpenError, ShmPublishError, ShmService, ShmUpdateError};
use gaitopt::gait::GaitClass;
use gaitopt_sweep::reference::stream::Setpoint;
use iceoryx2::port::publisher::{Publisher, PublisherCreateError};
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

/// Default service name of the setpoint stream.
pub const DEFAULT_SETPOINT_SERVICE_NAME: &str = "gaitopt/setpoint";
/// The iceoryx2 type name of [`SetpointMessage`]; `v1` is
/// [`SETPOINT_LAYOUT_VERSION`] (a layout change gets a new name).
pub const SETPOINT_TYPE_NAME: &str = "gaitopt::SetpointMessage::v1";
/// Value of [`SetpointMessage::layout_version`].
pub const SETPOINT_LAYOUT_VERSION: u32 = 1;
/// `history_size` of the setpoint service: a late subscriber gets the latest setpoint.
pub const SETPOINT_HISTORY_SIZE: usize = 1;
/// `subscriber_max_buffer_size`: 32 setpoints, 32 ms at 1 kHz; a slower
/// consumer loses the oldest (safe overflow), never blocks gaitopt.
pub const SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE: usize = 32;
/// `max_publishers`: one gaitopt per service name.
pub const SETPOINT_MAX_PUBLISHERS: usize = 1;
/// `max_subscribers`.
pub const SETPOINT_MAX_SUBSCRIBERS: usize = 8;
/// `max_nodes`.
pub const SETPOINT_MAX_NODES: usize = 20;
/// [`SetpointMessage::flags`] bit: the legs are kneed (knee fields hold data).
pub const SETPOINT_FLAG_KNEED: u32 = 1 << 0;

/// Source codes of [`SetpointMessage::source`]: what the stride is.
pub mod source_code {
    use gaitopt_sweep::reference::Source;
    /// Not stated (a publisher older than the field, which wrote 0).
    pub const UNSTATED: u32 = 0;
    /// `library`: a library gait.
    pub const LIBRARY: u32 = 1;
    /// `solved`: the gait solved at this speed between library speeds.
    pub const SOLVED: u32 = 2;
    /// `blend`: two library gaits blended (while that solve runs).
    pub const BLEND: u32 = 3;
    /// `transition`: a stride of an optimal transition between two gaits.
    pub const TRANSITION: u32 = 4;

    /// The code of a source.
    pub fn of(s: Source) -> u32 {
        match s {
            Source::Library => LIBRARY,
            Source::Solved => SOLVED,
            Source::Blend => BLEND,
            Source::Transition => TRANSITION,
        }
    }
}

/// Gait class codes of [`SetpointMessage::gait_class`].
pub mod gait_class_code {
    use gaitopt::gait::GaitClass;
    /// `other`.
    pub const OTHER: u32 = 0;
    /// `walk`.
    pub const WALK: u32 = 1;
    /// `run`.
    pub const RUN: u32 = 2;
    /// `grounded_run`.
    pub const GROUNDED_RUN: u32 = 3;
    /// `skip`.
    pub const SKIP: u32 = 4;
    /// `gallop`.
    pub const GALLOP: u32 = 5;
    /// `hop`.
    pub const HOP: u32 = 6;
    /// `pendular_run`.
    pub const PENDULAR_RUN: u32 = 7;

    /// The code of a class.
    pub fn of(c: GaitClass) -> u32 {
        match c {
            GaitClass::Walk => WALK,
            GaitClass::Run => RUN,
            GaitClass::GroundedRun => GROUNDED_RUN,
            GaitClass::Skip => SKIP,
            GaitClass::Gallop => GALLOP,
            GaitClass::Hop => HOP,
            GaitClass::PendularRun => PENDULAR_RUN,
            GaitClass::Other => OTHER,
        }
    }

    /// The class of a code (unknown codes: `Other`).
    pub fn class(code: u32) -> GaitClass {
        match code {
            WALK => GaitClass::Walk,
            RUN => GaitClass::Run,
            GROUNDED_RUN => GaitClass::GroundedRun,
            SKIP => GaitClass::Skip,
            GALLOP => GaitClass::Gallop,
            HOP => GaitClass::Hop,
            PENDULAR_RUN => GaitClass::PendularRun,
            _ => GaitClass::Other,
        }
    }
}

/// One leg of a [`SetpointMessage`] (88 bytes). SI, x forward, z up.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct SetpointLeg {
    /// Ground force on the body through this leg, N (zero off the ground).
    pub force_n: [f64; 3],
    /// Foot position, m.
    pub foot_position_m: [f64; 3],
    /// Leg length on the ground, m (0 off the ground).
    pub leg_length_m: f64,
    /// Knee angle, rad (kneed models, else 0).
    pub knee_angle_rad: f64,
    /// Knee angular velocity, rad/s (kneed models, else 0).
    pub knee_velocity_radps: f64,
    /// Knee moment, N·m (kneed models, else 0).
    pub knee_moment_nm: f64,
    /// 1 when the foot is on the ground, else 0.
    pub contact: u32,
    /// Always 0.
    pub reserved: u32,
}

/// One setpoint in shared memory (336 bytes, alignment 8): the fields of
/// `gaitopt_msgs/msg/GaitSetpoint`, SI units of the node's robot.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("gaitopt::SetpointMessage::v1")]
pub struct SetpointMessage {
    /// [`SETPOINT_LAYOUT_VERSION`].
    pub layout_version: u32,
    /// [`SETPOINT_FLAG_KNEED`].
    pub flags: u32,
    /// 1, 2, 3, … per publisher (one per tick).
    pub sequence: u64,
    /// When the setpoint was computed, ns since the UNIX epoch (the same
    /// stamp as the ROS message's header).
    pub stamp_ns: u64,
    /// When the setpoint was computed, monotonic ns since the stream started.
    pub monotonic_ns: u64,
    /// Stride counter, +1 per stride boundary.
    pub stride_index: u64,
    /// A [`gait_class_code`].
    pub gait_class: u32,
    /// A [`source_code`]: what the stride is (0 from a publisher that
    /// does not say).
    pub source: u32,
    /// Normalised phase in [0, 1).
    pub phase: f64,
    /// Last speed command (clamped), m/s.
    pub commanded_speed_mps: f64,
    /// Speed of the stride being played, m/s.
    pub actual_speed_mps: f64,
    /// Stride length D of the stride being played, m.
    pub stride_length_m: f64,
    /// Stride period T = D/V of the stride being played, s.
    pub stride_period_s: f64,
    /// COM position, m.
    pub com_position_m: [f64; 3],
    /// COM velocity, m/s.
    pub com_velocity_mps: [f64; 3],
    /// COM acceleration, m/s².
    pub com_acceleration_mps2: [f64; 3],
    /// Legs 1 and 2.
    pub legs: [SetpointLeg; 2],
}

impl SetpointMessage {
    /// Size in bytes.
    pub const SIZE: usize = std::mem::size_of::<SetpointMessage>();

    /// The message of `sp`; `kneed`: whether the legs are kneed.
    pub fn new(sp: &Setpoint, stamp: Stamp, kneed: bool) -> Self {
        let leg = |i: usize| {
            let l = &sp.legs[i];
            SetpointLeg {
                force_n: l.force_n,
                foot_position_m: l.foot_position_m,
                leg_length_m: l.leg_length_m,
                knee_angle_rad: l.knee_angle_rad,
                knee_velocity_radps: l.knee_velocity_radps,
                knee_moment_nm: l.knee_moment_nm,
                contact: u32::from(l.contact),
                reserved: 0,
            }
        };
        SetpointMessage {
            layout_version: SETPOINT_LAYOUT_VERSION,
            flags: if kneed { SETPOINT_FLAG_KNEED } else { 0 },
            sequence: stamp.sequence,
            stamp_ns: stamp.stamp_ns,
            monotonic_ns: stamp.monotonic_ns,
            stride_index: sp.stride_index,
            gait_class: gait_class_code::of(sp.gait_class),
            source: source_code::of(sp.source),
            phase: sp.phase,
            commanded_speed_mps: sp.commanded_speed_mps,
            actual_speed_mps: sp.actual_speed_mps,
            stride_length_m: sp.stride_length_m,
            stride_period_s: sp.stride_period_s,
            com_position_m: sp.com_position_m,
            com_velocity_mps: sp.com_velocity_mps,
            com_acceleration_mps2: sp.com_acceleration_mps2,
            legs: [leg(0), leg(1)],
        }
    }

    /// The gait class.
    pub fn class(&self) -> GaitClass {
        gait_class_code::class(self.gait_class)
    }
}

/// Sequence number and times of one setpoint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stamp {
    /// 1, 2, 3, …
    pub sequence: u64,
    /// ns since the UNIX epoch.
    pub stamp_ns: u64,
    /// Monotonic ns since the stream started.
    pub monotonic_ns: u64,
}

type SetpointPort = Publisher<ShmService, SetpointMessage, ()>;
type SetpointService = PubSubFactory<ShmService, SetpointMessage, ()>;

fn open_setpoint_service(
    name: &str,
    node_name: &str,
) -> Result<(Node<ShmService>, SetpointService), ShmOpenError> {
    let sname = super::service_name(name)?;
    // the ROS node (or the consumer's program) handles SIGINT/SIGTERM itself
    let node = super::create_node(node_name, false)?;
    let service = super::open_or_create_retrying(
        name,
        || {
            node.service_builder(&sname)
                .publish_subscribe::<SetpointMessage>()
                .history_size(SETPOINT_HISTORY_SIZE)
                .subscriber_max_buffer_size(SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE)
                .max_publishers(SETPOINT_MAX_PUBLISHERS)
                .max_subscribers(SETPOINT_MAX_SUBSCRIBERS)
                .max_nodes(SETPOINT_MAX_NODES)
                .open_or_create()
        },
        |reason| ShmOpenError::SetpointIncompatible {
            service: name.to_string(),
            reason,
        },
    )?;
    Ok((node, service))
}

/// Publishes [`SetpointMessage`]s (the ROS node's setpoint thread owns one).
///
/// `Send`, not `Sync`. The owner calls [`SetpointPublisher::update_connections`]
/// now and then (the node: every 50 ms) so that late subscribers connect.
pub struct SetpointPublisher {
    // field order is drop order: port, service, node
    port: SetpointPort,
    _service: SetpointService,
    _node: Node<ShmService>,
    name: String,
}

impl std::fmt::Debug for SetpointPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetpointPublisher")
            .field("service", &self.name)
            .finish()
    }
}

impl SetpointPublisher {
    /// Open (or create) `service_name` with the settings above and create its publisher.
    pub fn new(service_name: &str) -> Result<Self, ShmOpenError> {
        let (node, service) = open_setpoint_service(service_name, "gaitopt-setpoint")?;
        let port = service.publisher_builder().create().map_err(|e| match e {
            PublisherCreateError::ExceedsMaxSupportedPublishers => ShmOpenError::PublisherExists {
                service: service_name.to_string(),
            },
            reason => ShmOpenError::Publisher {
                service: service_name.to_string(),
                reason,
            },
        })?;
        Ok(SetpointPublisher {
            port,
            _service: service,
            _node: node,
            name: service_name.to_string(),
        })
    }

    /// The service name.
    pub fn service_name(&self) -> &str {
        &self.name
    }

    /// Publish one setpoint (copied into a loaned sample: 336 bytes).
    pub fn publish(&self, msg: &SetpointMessage) -> Result<(), ShmPublishError> {
        let sample = self.port.loan_uninit().map_err(ShmPublishError::Loan)?;
        let sample = sample.write_payload(*msg);
        sample.send().map_err(ShmPublishError::Send)?;
        Ok(())
    }

    /// Connect new subscribers (and hand them the latest setpoint).
    pub fn update_connections(&self) -> Result<(), ShmUpdateError> {
        self.port
            .update_connections()
            .map_err(ShmUpdateError::Connection)
    }
}

/// A Rust consumer of the setpoint service.
pub struct SetpointSubscriber {
    port: Subscriber<ShmService, SetpointMessage, ()>,
    _service: SetpointService,
    _node: Node<ShmService>,
}

impl std::fmt::Debug for SetpointSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetpointSubscriber").finish_non_exhaustive()
    }
}

impl SetpointSubscriber {
    /// Open (or create) `service_name` and subscribe.
    pub fn new(service_name: &str) -> Result<Self, ShmOpenError> {
        let (node, service) = open_setpoint_service(service_name, "gaitopt-setpoint-consumer")?;
        let port = service
            .subscriber_builder()
            .buffer_size(SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE)
            .create()
            .map_err(|e| match e {
                SubscriberCreateError::ExceedsMaxSupportedSubscribers => {
                    ShmOpenError::TooManySubscribers {
                        service: service_name.to_string(),
                    }
                }
                reason => ShmOpenError::Subscriber {
                    service: service_name.to_string(),
                    reason,
                },
            })?;
        Ok(SetpointSubscriber {
            port,
            _service: service,
            _node: node,
        })
    }

    /// The next queued setpoint (a copy), if any; never blocks. A message of
    /// another layout version is an error.
    pub fn receive(&self) -> Result<Option<SetpointMessage>, super::ShmReceiveError> {
        let Some(s) = self
            .port
            .receive()
            .map_err(super::ShmReceiveError::Receive)?
        else {
            return Ok(None);
        };
        let m = *s.payload();
        if m.layout_version != SETPOINT_LAYOUT_VERSION {
            return Err(super::ShmReceiveError::InvalidMessage(format!(
                "setpoint layout version {}, expected {SETPOINT_LAYOUT_VERSION}",
                m.layout_version
            )));
        }
        Ok(Some(m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    /// The offsets of docs/shm.md and docs/gaitopt_shm.h (the pytest
    /// `test_setpoint_c_header_matches_ctypes` compares the C header with
    /// the ctypes mirror of tools/shm_setpoint.py).
    #[test]
    fn setpoint_layout_matches_the_documented_one() {
        assert_eq!(size_of::<SetpointLeg>(), 88);
        assert_eq!(offset_of!(SetpointLeg, force_n), 0);
        assert_eq!(offset_of!(SetpointLeg, foot_position_m), 24);
        assert_eq!(offset_of!(SetpointLeg, leg_length_m), 48);
        assert_eq!(offset_of!(SetpointLeg, knee_angle_rad), 56);
        assert_eq!(offset_of!(SetpointLeg, knee_velocity_radps), 64);
        assert_eq!(offset_of!(SetpointLeg, knee_moment_nm), 72);
        assert_eq!(offset_of!(SetpointLeg, contact), 80);
        assert_eq!(offset_of!(SetpointLeg, reserved), 84);
        assert_eq!(SetpointMessage::SIZE, 336);
        assert_eq!(align_of::<SetpointMessage>(), 8);
        assert_eq!(offset_of!(SetpointMessage, layout_version), 0);
        assert_eq!(offset_of!(SetpointMessage, flags), 4);
        assert_eq!(offset_of!(SetpointMessage, sequence), 8);
        assert_eq!(offset_of!(SetpointMessage, stamp_ns), 16);
        assert_eq!(offset_of!(SetpointMessage, monotonic_ns), 24);
        assert_eq!(offset_of!(SetpointMessage, stride_index), 32);
        assert_eq!(offset_of!(SetpointMessage, gait_class), 40);
        assert_eq!(offset_of!(SetpointMessage, source), 44);
        assert_eq!(offset_of!(SetpointMessage, phase), 48);
        assert_eq!(offset_of!(SetpointMessage, commanded_speed_mps), 56);
        assert_eq!(offset_of!(SetpointMessage, actual_speed_mps), 64);
        assert_eq!(offset_of!(SetpointMessage, stride_length_m), 72);
        assert_eq!(offset_of!(SetpointMessage, stride_period_s), 80);
        assert_eq!(offset_of!(SetpointMessage, com_position_m), 88);
        assert_eq!(offset_of!(SetpointMessage, com_velocity_mps), 112);
        assert_eq!(offset_of!(SetpointMessage, com_acceleration_mps2), 136);
        assert_eq!(offset_of!(SetpointMessage, legs), 160);
        assert_eq!(SETPOINT_TYPE_NAME, "gaitopt::SetpointMessage::v1");
    }

    #[test]
    fn gait_class_codes_round_trip() {
        for c in GaitClass::ALL {
            assert_eq!(gait_class_code::class(gait_class_code::of(c)), c);
        }
    }
}
