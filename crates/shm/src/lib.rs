//! Zero-copy shared-memory output of optimal gaits through iceoryx2.
//!
//! A [`GaitPublisher`] offers every optimal gait on an iceoryx2
//! publish–subscribe service (default [`DEFAULT_SERVICE_NAME`]) as one
//! fixed-layout [`GaitMessage`] (see `docs/shm.md` and `docs/gaitopt_shm.h`).
//! Consumers in Rust ([`GaitSubscriber`], `crates/shm/examples/shm_consumer.rs`), Python
//! (`tools/shm_consumer.py`) or C/C++ map the same memory; nothing is
//! serialised.
//!
//! # Service settings
//!
//! The service is created by whoever comes first (publisher or consumer), so
//! every party must request the same settings; they are stated once here:
//!
//! | setting | value |
//! |---|---|
//! | messaging pattern | publish–subscribe |
//! | payload type name | [`TYPE_NAME`] (`gaitopt::GaitMessage::v2`), size 426 440, alignment 8 |
//! | user header | none (`()`, size 0, alignment 1) |
//! | `history_size` | [`HISTORY_SIZE`] = 1: a late subscriber gets the latest gait |
//! | `subscriber_max_buffer_size` | [`SUBSCRIBER_MAX_BUFFER_SIZE`] = 4 |
//! | `max_publishers` | [`MAX_PUBLISHERS`] = 1 |
//! | `max_subscribers` | [`MAX_SUBSCRIBERS`] = 8 |
//! | `max_nodes` | [`MAX_NODES`] = 20 |
//! | safe overflow | on (iceoryx2's default): a slow consumer loses its oldest gait, never blocks gaitopt |
//!
//! # Lifecycle
//!
//! History is delivered to a late subscriber only when the publisher updates
//! its connections; [`GaitPublisher::start_background_updates`] does that on a
//! thread, [`GaitPublisher::linger`] in the caller's thread (and returns on
//! SIGINT/SIGTERM). Dropping the publisher removes the service when it was
//! the last user. Resources left by a SIGKILLed process are removed when the
//! next iceoryx2 node is created (iceoryx2's `cleanup_dead_nodes_on_creation`).

mod layout;
pub mod setpoint;

pub use layout::{
    cost_code, model_code, phase_kind, status_code, structure_code, GaitHeader, GaitMessage,
    GaitPhase, FLAG_KNEE_DATA, FLAG_SYMMETRIC, LAYOUT_VERSION, MAX_PHASES, MAX_SAMPLES,
    NAME_CAPACITY, SAMPLE_FIELDS, TYPE_NAME,
};

pub use setpoint::{
    SetpointLeg, SetpointMessage, SetpointPublisher, SetpointSubscriber,
    DEFAULT_SETPOINT_SERVICE_NAME, SETPOINT_TYPE_NAME,
};

use gaitopt::search::Solution;
use iceoryx2::node::{NodeCreationFailure, NodeWaitFailure};
use iceoryx2::port::publisher::{Publisher, PublisherCreateError};
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::port::update_connections::{ConnectionFailure, UpdateConnections};
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Default service name.
pub const DEFAULT_SERVICE_NAME: &str = "gaitopt/optimal_gait";
/// `history_size` of the service: the latest gait is kept for late subscribers.
pub const HISTORY_SIZE: usize = 1;
/// `subscriber_max_buffer_size` of the service (gaits a consumer may have queued).
pub const SUBSCRIBER_MAX_BUFFER_SIZE: usize = 4;
/// `max_publishers` of the service: one gaitopt per service name.
pub const MAX_PUBLISHERS: usize = 1;
/// `max_subscribers` of the service.
pub const MAX_SUBSCRIBERS: usize = 8;
/// `max_nodes` of the service.
pub const MAX_NODES: usize = 20;
/// Period of [`GaitPublisher::linger`]'s connection updates, and the
/// recommended period of [`GaitPublisher::start_background_updates`].
pub const DEFAULT_UPDATE_PERIOD: Duration = Duration::from_millis(50);

/// The iceoryx2 service variant: inter-process, with thread-safe ports (so the
/// publisher can be updated from a background thread). It shares its
/// resources with `ipc::Service` (and the Python/C++ bindings' `Ipc`).
pub type ShmService = ipc_threadsafe::Service;

type GaitPort = Publisher<ShmService, GaitMessage, ()>;
type GaitService = PubSubFactory<ShmService, GaitMessage, ()>;

/// Errors of opening a publisher or subscriber.
#[derive(Debug, thiserror::Error)]
pub enum ShmOpenError {
    /// The service name is not a valid iceoryx2 service name.
    #[error("invalid shared-memory service name `{name}`: {reason}")]
    InvalidServiceName {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// The iceoryx2 node could not be created.
    #[error("cannot create the iceoryx2 node: {0}")]
    Node(NodeCreationFailure),
    /// The service exists with settings other than gaitopt's.
    #[error(
        "shared-memory service `{service}` exists with settings incompatible with gaitopt's ({reason}); \
         every publisher and consumer must open it with payload `{TYPE_NAME}` ({size} bytes, alignment 8), \
         history_size = {HISTORY_SIZE}, subscriber_max_buffer_size = {SUBSCRIBER_MAX_BUFFER_SIZE}, \
         max_publishers = {MAX_PUBLISHERS}, max_subscribers = {MAX_SUBSCRIBERS}, max_nodes = {MAX_NODES} \
         (see docs/shm.md); stop the process that created it or choose another service name",
        size = GaitMessage::SIZE
    )]
    Incompatible {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: PublishSubscribeOpenError,
    },
    /// The setpoint service exists with settings other than gaitopt's.
    #[error(
        "shared-memory service `{service}` exists with settings incompatible with gaitopt's setpoints ({reason}); \
         every publisher and consumer must open it with payload `{}` ({} bytes, alignment 8), \
         history_size = {}, subscriber_max_buffer_size = {}, max_publishers = {}, max_subscribers = {}, max_nodes = {} \
         (see docs/shm.md); stop the process that created it or choose another service name",
        setpoint::SETPOINT_TYPE_NAME, SetpointMessage::SIZE, setpoint::SETPOINT_HISTORY_SIZE,
        setpoint::SETPOINT_SUBSCRIBER_MAX_BUFFER_SIZE, setpoint::SETPOINT_MAX_PUBLISHERS,
        setpoint::SETPOINT_MAX_SUBSCRIBERS, setpoint::SETPOINT_MAX_NODES
    )]
    SetpointIncompatible {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: PublishSubscribeOpenError,
    },
    /// The service could not be opened or created for another reason.
    #[error("cannot open or create shared-memory service `{service}`: {reason}")]
    Service {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: PublishSubscribeOpenOrCreateError,
    },
    /// Another publisher (another gaitopt) already serves this service.
    #[error(
        "shared-memory service `{service}` already has a publisher (another gaitopt?); \
         at most {MAX_PUBLISHERS} is allowed; choose another service name"
    )]
    PublisherExists {
        /// The service name.
        service: String,
    },
    /// The publisher port could not be created.
    #[error("cannot create the publisher of `{service}`: {reason}")]
    Publisher {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: PublisherCreateError,
    },
    /// The service already has [`MAX_SUBSCRIBERS`] subscribers.
    #[error("shared-memory service `{service}` already has the maximum of {MAX_SUBSCRIBERS} subscribers")]
    TooManySubscribers {
        /// The service name.
        service: String,
    },
    /// The subscriber port could not be created.
    #[error("cannot create a subscriber of `{service}`: {reason}")]
    Subscriber {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: SubscriberCreateError,
    },
}

/// Errors of [`GaitPublisher::publish`]. Nothing is sent on any of them.
#[derive(Debug, thiserror::Error)]
pub enum ShmPublishError {
    /// More samples than [`MAX_SAMPLES`]; nothing is published (no decimation).
    #[error(
        "gait has {samples} samples, more than the {max} a shared-memory message holds; \
         nothing published; lower --intervals / --double-intervals (walking fits up to 1600 intervals)"
    )]
    PayloadTooLarge {
        /// Samples of the gait.
        samples: usize,
        /// [`MAX_SAMPLES`].
        max: usize,
    },
    /// More phases than [`MAX_PHASES`].
    #[error("gait has {phases} phases, more than the {max} a shared-memory message holds")]
    TooManyPhases {
        /// Phases of the gait.
        phases: usize,
        /// [`MAX_PHASES`].
        max: usize,
    },
    /// A sample array is not as long as `t` (knee arrays may also be empty).
    #[error("sample array `{field}` has {len} entries, expected {expected}")]
    InconsistentSamples {
        /// The array.
        field: &'static str,
        /// Its length.
        len: usize,
        /// Length of `t`.
        expected: usize,
    },
    /// A name does not fit into [`NAME_CAPACITY`] − 1 bytes.
    #[error("{field} `{value}` is longer than {max} bytes", max = NAME_CAPACITY - 1)]
    NameTooLong {
        /// The field.
        field: &'static str,
        /// Its value.
        value: String,
    },
    /// No shared-memory sample could be loaned.
    #[error("cannot loan a shared-memory sample: {0}")]
    Loan(LoanError),
    /// The sample could not be delivered.
    #[error("cannot send the gait: {0}")]
    Send(SendError),
}

/// Errors of a connection update.
#[derive(Debug, thiserror::Error)]
pub enum ShmUpdateError {
    /// iceoryx2 could not connect a subscriber.
    #[error("cannot update the shared-memory connections: {0}")]
    Connection(ConnectionFailure),
    /// The background update thread could not be started.
    #[error("cannot start the shared-memory update thread: {0}")]
    Thread(std::io::Error),
}

/// Errors of [`GaitSubscriber::receive`].
#[derive(Debug, thiserror::Error)]
pub enum ShmReceiveError {
    /// iceoryx2 could not receive.
    #[error("cannot receive from the shared-memory service: {0}")]
    Receive(ReceiveError),
    /// The message is not a valid gaitopt message of this layout version.
    #[error("invalid gait message: {0}")]
    InvalidMessage(String),
}

/// How a [`GaitPublisher::linger`] or a [`GaitSubscriber::wait`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitEnd {
    /// The time passed.
    Elapsed,
    /// SIGINT or SIGTERM arrived: shut down.
    Terminated,
}

/// Validate a service name (cheap; no shared memory is touched).
pub fn service_name(name: &str) -> Result<ServiceName, ShmOpenError> {
    ServiceName::new(name).map_err(|e| ShmOpenError::InvalidServiceName {
        name: name.to_string(),
        reason: match e {
            iceoryx2::service::service_name::ServiceNameError::InvalidContent => {
                "invalid content (empty?)".to_string()
            }
            iceoryx2::service::service_name::ServiceNameError::ExceedsMaximumLength => format!(
                "longer than the maximum of {} bytes",
                ServiceName::max_len()
            ),
        },
    })
}

/// Check, without touching shared memory, that `sol` fits into a
/// [`GaitMessage`] (the checks [`GaitPublisher::publish`] makes first).
pub fn check_fits(sol: &Solution) -> Result<(), ShmPublishError> {
    layout::check(sol)
}

/// Nanoseconds since the UNIX epoch, now.
pub fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

pub(crate) fn is_incompatible(e: PublishSubscribeOpenError) -> bool {
    use PublishSubscribeOpenError as E;
    matches!(
        e,
        E::IncompatibleTypes
            | E::IncompatibleMessagingPattern
            | E::IncompatibleAttributes
            | E::DoesNotSupportRequestedMinBufferSize
            | E::DoesNotSupportRequestedMinHistorySize
            | E::DoesNotSupportRequestedMinSubscriberBorrowedSamples
            | E::DoesNotSupportRequestedAmountOfPublishers
            | E::DoesNotSupportRequestedAmountOfSubscribers
            | E::DoesNotSupportRequestedAmountOfNodes
            | E::IncompatibleOverflowBehavior
            | E::VersionMismatch
    )
}

/// Node and service with gaitopt's settings.
fn open_service(
    name: &str,
    node_name: &str,
    handle_signals: bool,
) -> Result<(Node<ShmService>, GaitService), ShmOpenError> {
    let sname = service_name(name)?;
    let node = create_node(node_name, handle_signals)?;
    let service = open_or_create_retrying(
        name,
        || {
            node.service_builder(&sname)
                .publish_subscribe::<GaitMessage>()
                .history_size(HISTORY_SIZE)
                .subscriber_max_buffer_size(SUBSCRIBER_MAX_BUFFER_SIZE)
                .max_publishers(MAX_PUBLISHERS)
                .max_subscribers(MAX_SUBSCRIBERS)
                .max_nodes(MAX_NODES)
                .open_or_create()
        },
        |reason| ShmOpenError::Incompatible {
            service: name.to_string(),
            reason,
        },
    )?;
    Ok((node, service))
}

/// An iceoryx2 node named `node_name` (if the name is valid), handling
/// SIGINT/SIGTERM itself only when `handle_signals`.
pub(crate) fn create_node(
    node_name: &str,
    handle_signals: bool,
) -> Result<Node<ShmService>, ShmOpenError> {
    let mode = if handle_signals {
        SignalHandlingMode::HandleTerminationRequests
    } else {
        SignalHandlingMode::Disabled
    };
    let mut builder = NodeBuilder::new().signal_handling_mode(mode);
    if let Ok(n) = NodeName::new(node_name) {
        builder = builder.name(&n);
    }
    builder.create::<ShmService>().map_err(ShmOpenError::Node)
}

/// `open` (a publish–subscribe open-or-create of service `name`), retried
/// for up to ~1 s while the service is transient: torn down by its last
/// user, or being created concurrently. A service whose settings differ
/// from ours is `incompatible(reason)`; any other failure is final.
pub(crate) fn open_or_create_retrying<S>(
    name: &str,
    mut open: impl FnMut() -> Result<S, PublishSubscribeOpenOrCreateError>,
    incompatible: impl Fn(PublishSubscribeOpenError) -> ShmOpenError,
) -> Result<S, ShmOpenError> {
    use PublishSubscribeOpenError as O;
    use PublishSubscribeOpenOrCreateError as E;
    let mut attempt = 0;
    loop {
        match open() {
            Ok(s) => return Ok(s),
            Err(E::PublishSubscribeOpenError(o)) if is_incompatible(o) => {
                return Err(incompatible(o))
            }
            Err(
                e @ (E::SystemInFlux
                | E::PublishSubscribeOpenError(O::IsMarkedForDestruction | O::DoesNotExist)),
            ) => {
                attempt += 1;
                if attempt > 100 {
                    return Err(ShmOpenError::Service {
                        service: name.to_string(),
                        reason: e,
                    });
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => {
                return Err(ShmOpenError::Service {
                    service: name.to_string(),
                    reason: e,
                })
            }
        }
    }
}

struct Updater {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<()>,
}

/// Publishes optimal gaits on an iceoryx2 service; used by `gaitopt solve
/// --publish-shm` and the ROS node.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let solution: gaitopt::search::Solution = todo!();
/// use gaitopt_shm::{GaitPublisher, DEFAULT_SERVICE_NAME, DEFAULT_UPDATE_PERIOD};
/// let mut publisher = GaitPublisher::new(DEFAULT_SERVICE_NAME)?;
/// publisher.start_background_updates(DEFAULT_UPDATE_PERIOD)?; // serve late joiners
/// let seq = publisher.publish(&solution)?;
/// # Ok(()) }
/// ```
///
/// `GaitPublisher` is `Send` (not `Sync`: share it behind a `Mutex`).
/// Dropping it stops the update thread and releases the service.
pub struct GaitPublisher {
    // field order is drop order: thread, port, service, node
    updater: Option<Updater>,
    port: Arc<GaitPort>,
    service: GaitService,
    node: Node<ShmService>,
    name: String,
    sequence: AtomicU64,
}

impl std::fmt::Debug for GaitPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GaitPublisher")
            .field("service", &self.name)
            .field("sequence", &self.sequence.load(Ordering::Relaxed))
            .field("background_updates", &self.updater.is_some())
            .finish()
    }
}

impl GaitPublisher {
    /// Open (or create) `service_name` with gaitopt's settings and create its
    /// publisher. SIGINT/SIGTERM are caught once [`GaitPublisher::linger`] or
    /// [`GaitPublisher::wait`] ran; use [`GaitPublisher::with_signal_handling`]
    /// with `false` if the caller handles signals itself (e.g. a ROS executor).
    pub fn new(service_name: &str) -> Result<Self, ShmOpenError> {
        Self::with_signal_handling(service_name, true)
    }

    /// As [`GaitPublisher::new`]; `handle_signals = false` leaves SIGINT and
    /// SIGTERM alone (then [`GaitPublisher::linger`] never reports
    /// [`WaitEnd::Terminated`]).
    pub fn with_signal_handling(
        service_name: &str,
        handle_signals: bool,
    ) -> Result<Self, ShmOpenError> {
        let (node, service) = open_service(service_name, "gaitopt", handle_signals)?;
        let port = service.publisher_builder().create().map_err(|e| match e {
            PublisherCreateError::ExceedsMaxSupportedPublishers => ShmOpenError::PublisherExists {
                service: service_name.to_string(),
            },
            reason => ShmOpenError::Publisher {
                service: service_name.to_string(),
                reason,
            },
        })?;
        Ok(GaitPublisher {
            updater: None,
            port: Arc::new(port),
            service,
            node,
            name: service_name.to_string(),
            sequence: AtomicU64::new(0),
        })
    }

    /// The service name.
    pub fn service_name(&self) -> &str {
        &self.name
    }

    /// Sequence number of the last published gait (0: none yet).
    pub fn last_sequence(&self) -> u64 {
        self.sequence.load(Ordering::Relaxed)
    }

    /// Subscribers connected to the service now.
    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// Publish `sol` (written in place into shared memory) and return its
    /// sequence number (1, 2, …). A gait that does not fit is refused before
    /// any shared memory is touched.
    pub fn publish(&self, sol: &Solution) -> Result<u64, ShmPublishError> {
        layout::check(sol)?;
        let mut sample = self.port.loan_uninit().map_err(ShmPublishError::Loan)?;
        let seq = self.sequence.load(Ordering::Relaxed) + 1;
        GaitMessage::write_uninit(sample.payload_mut(), sol, seq, now_ns())?;
        // SAFETY: write_uninit initialised the whole payload.
        let sample = unsafe { sample.assume_init() };
        sample.send().map_err(ShmPublishError::Send)?;
        self.sequence.store(seq, Ordering::Relaxed);
        Ok(seq)
    }

    /// Connect new subscribers and deliver the history (the latest gait) to
    /// them. Call it periodically, or use
    /// [`GaitPublisher::start_background_updates`].
    pub fn update_connections(&self) -> Result<(), ShmUpdateError> {
        self.port
            .update_connections()
            .map_err(ShmUpdateError::Connection)
    }

    /// Run [`GaitPublisher::update_connections`] every `period` on a
    /// background thread until [`GaitPublisher::stop_background_updates`] or
    /// drop. Connection failures (e.g. of a crashed consumer) are retried on
    /// the next period; they never stop the thread. Calling it again replaces
    /// the period.
    pub fn start_background_updates(&mut self, period: Duration) -> Result<(), ShmUpdateError> {
        self.stop_background_updates();
        let stop = Arc::new(AtomicBool::new(false));
        let port = Arc::clone(&self.port);
        let flag = Arc::clone(&stop);
        let handle = std::thread::Builder::new()
            .name("gaitopt-shm-update".into())
            .spawn(move || {
                let step = period
                    .min(Duration::from_millis(20))
                    .max(Duration::from_millis(1));
                let mut since = Duration::ZERO;
                while !flag.load(Ordering::Relaxed) {
                    if since >= period {
                        let _ = port.update_connections();
                        since = Duration::ZERO;
                    }
                    std::thread::sleep(step);
                    since += step;
                }
            })
            .map_err(ShmUpdateError::Thread)?;
        // first update right away
        let _ = self.port.update_connections();
        self.updater = Some(Updater { stop, handle });
        Ok(())
    }

    /// Stop the background thread, if any (joins it).
    pub fn stop_background_updates(&mut self) {
        if let Some(u) = self.updater.take() {
            u.stop.store(true, Ordering::Relaxed);
            let _ = u.handle.join();
        }
    }

    /// Serve late joiners for `duration` (`None`: until a signal), updating
    /// the connections every [`DEFAULT_UPDATE_PERIOD`]. Returns
    /// [`WaitEnd::Terminated`] early on SIGINT/SIGTERM.
    pub fn linger(&self, duration: Option<Duration>) -> Result<WaitEnd, ShmUpdateError> {
        let start = std::time::Instant::now();
        loop {
            self.update_connections()?;
            let left = match duration {
                Some(d) => match d.checked_sub(start.elapsed()) {
                    Some(l) if !l.is_zero() => l,
                    _ => return Ok(WaitEnd::Elapsed),
                },
                None => DEFAULT_UPDATE_PERIOD,
            };
            if self.wait(left.min(DEFAULT_UPDATE_PERIOD)) == WaitEnd::Terminated {
                return Ok(WaitEnd::Terminated);
            }
        }
    }

    /// Sleep `d` through iceoryx2 (catching SIGINT/SIGTERM from then on, when
    /// signal handling is on).
    pub fn wait(&self, d: Duration) -> WaitEnd {
        wait(&self.node, d)
    }
}

impl Drop for GaitPublisher {
    fn drop(&mut self) {
        self.stop_background_updates();
    }
}

fn wait(node: &Node<ShmService>, d: Duration) -> WaitEnd {
    match node.wait(d) {
        Ok(()) => WaitEnd::Elapsed,
        Err(NodeWaitFailure::TerminationRequest | NodeWaitFailure::Interrupt) => {
            WaitEnd::Terminated
        }
    }
}

/// A received gait: a zero-copy view into shared memory (derefs to
/// [`GaitMessage`]); the memory is returned to the publisher on drop.
pub struct GaitSample(Sample<ShmService, GaitMessage, ()>);

impl std::ops::Deref for GaitSample {
    type Target = GaitMessage;
    fn deref(&self) -> &GaitMessage {
        self.0.payload()
    }
}

impl std::fmt::Debug for GaitSample {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("GaitSample").field(&self.header).finish()
    }
}

/// A Rust consumer of the gait service (see `crates/shm/examples/shm_consumer.rs`).
pub struct GaitSubscriber {
    port: Subscriber<ShmService, GaitMessage, ()>,
    _service: GaitService,
    node: Node<ShmService>,
}

impl std::fmt::Debug for GaitSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GaitSubscriber").finish_non_exhaustive()
    }
}

impl GaitSubscriber {
    /// Open (or create) `service_name` with gaitopt's settings and subscribe.
    /// The latest gait (if a publisher has one) arrives once the publisher
    /// updates its connections.
    pub fn new(service_name: &str) -> Result<Self, ShmOpenError> {
        let (node, service) = open_service(service_name, "gaitopt-consumer", true)?;
        let port = service
            .subscriber_builder()
            .buffer_size(SUBSCRIBER_MAX_BUFFER_SIZE)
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
        Ok(GaitSubscriber {
            port,
            _service: service,
            node,
        })
    }

    /// The next queued gait, if any (never blocks).
    pub fn receive(&self) -> Result<Option<GaitSample>, ShmReceiveError> {
        let Some(s) = self.port.receive().map_err(ShmReceiveError::Receive)? else {
            return Ok(None);
        };
        let h = &s.payload().header;
        if h.layout_version != LAYOUT_VERSION {
            return Err(ShmReceiveError::InvalidMessage(format!(
                "layout version {}, expected {LAYOUT_VERSION}",
                h.layout_version
            )));
        }
        if h.sample_count as usize > MAX_SAMPLES || h.phase_count as usize > MAX_PHASES {
            return Err(ShmReceiveError::InvalidMessage(format!(
                "{} samples / {} phases exceed the capacity {MAX_SAMPLES} / {MAX_PHASES}",
                h.sample_count, h.phase_count
            )));
        }
        Ok(Some(GaitSample(s)))
    }

    /// Sleep `d`; [`WaitEnd::Terminated`] on SIGINT/SIGTERM.
    pub fn wait(&self, d: Duration) -> WaitEnd {
        wait(&self.node, d)
    }
}
